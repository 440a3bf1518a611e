//! A stream's state in a checkpoint: its generators (by seed and draw count), the sampled
//! particle not yet due, the backlog and the counts.
use super::{generators, Stream};
use crate::checkpoint::{CheckpointError, StateReader, StateWriter};
use crate::materials::MaterialId;
use rand::RngCore;
use rand_pcg::Pcg64;

/// A `Pcg64` that counts its steps (one per `u32` or `u64` drawn), so that a checkpoint
/// restores it exactly by seeding it anew and advancing it that many steps.
#[derive(Debug, Clone)]
pub(super) struct CountedPcg {
    rng: Pcg64,
    /// Generator steps since the seed.
    steps: u128,
}

impl CountedPcg {
    /// The size and position generators of `seed` ([`generators`]), counted.
    pub(super) fn pair(seed: u64) -> (Self, Self) {
        let (a, b) = generators(seed);
        let counted = |rng| CountedPcg { rng, steps: 0 };
        (counted(a), counted(b))
    }

    /// The generator `steps` steps after `start`.
    fn advanced(mut start: Pcg64, steps: u128) -> Self {
        start.advance(steps);
        CountedPcg { rng: start, steps }
    }
}

impl RngCore for CountedPcg {
    fn next_u32(&mut self) -> u32 {
        self.steps += 1;
        self.rng.next_u32()
    }

    fn next_u64(&mut self) -> u64 {
        self.steps += 1;
        self.rng.next_u64()
    }

    /// One step per 8 bytes or part of them, as `Pcg64` fills them.
    fn fill_bytes(&mut self, dest: &mut [u8]) {
        self.steps += dest.len().div_ceil(8) as u128;
        self.rng.fill_bytes(dest);
    }
}

/// Appends a (radius \[m\], material) sample.
fn save_sample(w: &mut StateWriter, (radius, material): (f64, MaterialId)) {
    w.f64(radius);
    w.u32(u32::from(material.0));
}

impl Stream {
    /// Reads a sample written by [`save_sample`]; its material must be one of the stream's.
    fn restore_sample(&self, r: &mut StateReader) -> Result<(f64, MaterialId), CheckpointError> {
        let radius = r.f64()?;
        let m = r.u32()?;
        if m as usize >= self.materials.len() {
            return Err(r.error(format!("a stream particle of material {m}")));
        }
        Ok((radius, MaterialId(m as u16)))
    }

    /// Appends what the run changes to a checkpoint section.
    pub fn save_state(&self, w: &mut StateWriter) {
        w.u128(self.sizes.steps);
        w.u128(self.positions.steps);
        w.bool(self.next.is_some());
        if let Some(next) = self.next {
            save_sample(w, next);
        }
        w.len(self.backlog.len());
        self.backlog.iter().for_each(|&s| save_sample(w, s));
        w.f64(self.consumed);
        w.u64(self.inserted_total as u64);
        w.f64(self.inserted_mass);
    }

    /// Restores the state written by [`Stream::save_state`] into this stream, built from the
    /// same spec.
    pub fn restore_state(&mut self, r: &mut StateReader) -> Result<(), CheckpointError> {
        let (sizes, positions) = generators(self.spec.seed);
        self.sizes = CountedPcg::advanced(sizes, r.u128()?);
        self.positions = CountedPcg::advanced(positions, r.u128()?);
        self.next = if r.bool()? {
            Some(self.restore_sample(r)?)
        } else {
            None
        };
        let n = r.len(12)?;
        self.backlog = (0..n)
            .map(|_| self.restore_sample(r))
            .collect::<Result<_, _>>()?;
        self.consumed = r.f64()?;
        self.inserted_total = r.u64()? as usize;
        self.inserted_mass = r.f64()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    /// A counted generator restored from its draw count continues with the same numbers as
    /// the one it was saved from, whatever mix of draws came before.
    #[test]
    fn an_advanced_generator_continues_the_sequence() {
        let (mut a, _) = CountedPcg::pair(7);
        let mut bytes = [0u8; 13];
        for k in 0..100 {
            if k % 7 == 0 {
                a.fill_bytes(&mut bytes);
            } else if k % 3 == 0 {
                let _: u32 = a.random();
            } else {
                let _: f64 = a.random();
            }
        }
        let (start, _) = generators(7);
        let mut b = CountedPcg::advanced(start, a.steps);
        let next_a: Vec<f64> = (0..10).map(|_| a.random()).collect();
        let next_b: Vec<f64> = (0..10).map(|_| b.random()).collect();
        assert_eq!(next_a, next_b);
    }
}
