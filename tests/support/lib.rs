//! Holds nothing: the root package exists for the integration tests in `tests/`.
