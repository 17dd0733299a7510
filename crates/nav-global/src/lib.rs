//! nav-global (skeleton; filled by its issue).
