//! JSON export of a solved scenario.
