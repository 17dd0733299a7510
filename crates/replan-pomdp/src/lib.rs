//! replan-pomdp (skeleton; filled by its issue).
