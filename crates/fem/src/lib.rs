//! tephra-fem.
