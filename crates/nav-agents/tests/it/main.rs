//! Integration tests of nav-agents: the scenario files and format, and the sampler.

mod format;
mod sampler;
