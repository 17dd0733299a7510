//! replan-dqn (skeleton; filled by its issue).
