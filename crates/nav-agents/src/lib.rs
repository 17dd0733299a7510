//! nav-agents (skeleton; filled by its issue).
