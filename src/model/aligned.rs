//! Numbers whose first sits on a 64-byte boundary: a cache line, and an AVX-512 register. The
//! exact step reads its matrix a column at a time, 40 numbers (five lines) each; from an
//! address the allocator happened to give, every load of a wide kernel may straddle two lines,
//! and the step's cost depended on the heap's history.

/// A run of f64 kept 64-byte aligned in a buffer of seven more (where it starts is found again
/// from the buffer's address, so a clone, at another address, copies the run, not the buffer).
#[derive(Debug)]
pub struct Aligned {
    buffer: Vec<f64>,
    len: usize,
}

/// f64s a 64-byte line holds: the most a run can start past the buffer's start.
const LINE: usize = 8;

impl Aligned {
    pub fn new(values: &[f64]) -> Aligned {
        let mut aligned = Aligned { buffer: vec![0.0; values.len() + LINE - 1], len: values.len() };
        aligned.as_mut_slice().copy_from_slice(values);
        aligned
    }

    fn start(&self) -> usize {
        self.buffer.as_ptr().align_offset(64).min(LINE - 1)
    }

    pub fn as_slice(&self) -> &[f64] {
        &self.buffer[self.start()..][..self.len]
    }

    fn as_mut_slice(&mut self) -> &mut [f64] {
        let start = self.start();
        &mut self.buffer[start..][..self.len]
    }
}

impl Clone for Aligned {
    fn clone(&self) -> Aligned {
        Aligned::new(self.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_and_its_clones_start_on_a_line_and_keep_their_values() {
        let values: Vec<f64> = (0..45).map(|i| i as f64 * 0.5).collect();
        // Allocations of every size in between, so the buffers land at various addresses.
        let runs: Vec<(Vec<u8>, Aligned)> = (0..16).map(|k| (vec![0u8; k * 8 + 1], Aligned::new(&values))).collect();
        for (_, run) in &runs {
            for copy in [run, &run.clone()] {
                assert_eq!(copy.as_slice(), &values[..]);
                assert_eq!(copy.as_slice().as_ptr() as usize % 64, 0);
            }
        }
    }
}
