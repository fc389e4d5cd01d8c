//! Lifelong learning (in progress).
