//! replan-eval (skeleton; filled by its issue).
