//! tephra-io.
