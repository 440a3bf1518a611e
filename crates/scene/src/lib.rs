//! tephra-scene.
