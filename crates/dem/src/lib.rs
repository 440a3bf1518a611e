//! tephra-dem.
