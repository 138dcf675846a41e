//! Deterministic parallel reductions: the result never depends on the number of threads.
//!
//! Floating-point addition is not associative, so a sum split among threads as they come gives
//! different bits on 1 and 2 threads. Here the input is cut into chunks of a fixed size, each chunk
//! is summed in order, and the chunk sums are added in order.

use rayon::prelude::*;

/// Chunk length for reductions; fixed so that the summation order is fixed.
pub const REDUCE_CHUNK: usize = 1024;

/// Σ f(x) over `items`, bitwise identical on any number of threads.
pub fn det_sum<T: Sync, const N: usize>(
    items: &[T],
    f: impl Fn(&T) -> [f64; N] + Sync,
) -> [f64; N] {
    let partial: Vec<[f64; N]> = items
        .par_chunks(REDUCE_CHUNK)
        .map(|chunk| {
            let mut acc = [0.0; N];
            for item in chunk {
                let v = f(item);
                for (a, x) in acc.iter_mut().zip(v) {
                    *a += x;
                }
            }
            acc
        })
        .collect();
    let mut total = [0.0; N];
    for p in partial {
        for (t, x) in total.iter_mut().zip(p) {
            *t += x;
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn det_sum_is_bitwise_equal_on_one_and_two_threads() {
        let xs: Vec<f64> = (0..10_000)
            .map(|i| ((i as f64) * 0.37).sin() * 1e-3 + 1.0 / (1.0 + i as f64))
            .collect();
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let a = one.install(|| det_sum(&xs, |&x| [x, x * x]));
        let b = two.install(|| det_sum(&xs, |&x| [x, x * x]));
        assert_eq!(a[0].to_bits(), b[0].to_bits());
        assert_eq!(a[1].to_bits(), b[1].to_bits());
    }
}
