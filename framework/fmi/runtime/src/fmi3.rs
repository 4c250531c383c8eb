//! FMI 3.0 (placeholder while FMI 2.0 is brought up).
