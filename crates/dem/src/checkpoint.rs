//! The DEM's part of a checkpoint: the helpers its state owners share to save and restore
//! their arrays bitwise (`tephra_io::checkpoint` holds the container).
use nalgebra::Vector3;
pub use tephra_io::checkpoint::{CheckpointError, StateReader, StateWriter};

type V3 = Vector3<f64>;

/// Appends 3-vectors \[any unit\].
pub fn save_v3s(w: &mut StateWriter, xs: &[V3]) {
    let flat: Vec<[f64; 3]> = xs.iter().map(|&x| x.into()).collect();
    w.vec3s(&flat);
}

/// Reads 3-vectors written by [`save_v3s`].
pub fn restore_v3s(r: &mut StateReader) -> Result<Vec<V3>, CheckpointError> {
    Ok(r.vec3s()?.into_iter().map(V3::from).collect())
}

/// Reads 3-vectors written by [`save_v3s`], which must be `n` (`what` names them).
pub fn restore_v3s_of(
    r: &mut StateReader,
    n: usize,
    what: &str,
) -> Result<Vec<V3>, CheckpointError> {
    let xs = restore_v3s(r)?;
    if xs.len() != n {
        return Err(r.error(format!("{what}: {} entries, the scene has {n}", xs.len())));
    }
    Ok(xs)
}

/// Appends one 3-vector.
pub fn save_v3(w: &mut StateWriter, x: &V3) {
    x.iter().for_each(|&c| w.f64(c));
}

/// Reads one 3-vector written by [`save_v3`].
pub fn restore_v3(r: &mut StateReader) -> Result<V3, CheckpointError> {
    Ok(V3::new(r.f64()?, r.f64()?, r.f64()?))
}

/// Reads `f64` values that must be `n` (`what` names them).
pub fn restore_f64s_of(
    r: &mut StateReader,
    n: usize,
    what: &str,
) -> Result<Vec<f64>, CheckpointError> {
    let xs = r.f64s()?;
    if xs.len() != n {
        return Err(r.error(format!("{what}: {} entries, the scene has {n}", xs.len())));
    }
    Ok(xs)
}
