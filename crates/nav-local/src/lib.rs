//! nav-local (skeleton; filled by its issue).
