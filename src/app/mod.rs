//! The interactive explorer (see the explorer issue).
