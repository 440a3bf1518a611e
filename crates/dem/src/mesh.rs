//! Triangle-mesh walls (being written).
