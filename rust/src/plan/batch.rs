//! Many translated copies of one path, one planner per thread.

use super::path::TaskPath;
use super::Planner;
use crate::batch::OnError;
use crate::error::{BatchError, ErrorCode, Input};

/// The time of the fastest motion along each translated copy of `path`: `offsets` holds K
/// translations (3K values, m), `times` receives K durations (s). With the `parallel`
/// feature the paths are spread over all cores, one planner (a clone of `planner`, whose
/// vectors it reuses) per thread. A path that cannot be planned stops the batch
/// ([`OnError::Raise`]: the [`BatchError`] names the path and its offset) or gets NaN and
/// the code of its error ([`OnError::Mask`]).
///
/// # Panics
/// If `times` (or the codes) do not hold K values, or the path's slices disagree.
pub fn durations(
    planner: &Planner,
    path: &TaskPath<'_>,
    offsets: &[f64],
    times: &mut [f64],
    on_error: OnError<'_>,
) -> Result<usize, BatchError> {
    let k = offsets.len() / 3;
    assert!(offsets.len() == 3 * k && times.len() == k, "3K offsets and K times");
    let mut codes = match on_error {
        OnError::Raise => None,
        OnError::Mask(c) => {
            assert_eq!(c.len(), k, "one error code per path");
            Some(c)
        }
    };
    let run = |start: usize, times: &mut [f64], mut codes: Option<&mut [u8]>| -> Result<usize, BatchError> {
        let mut p = planner.clone();
        let mut failed = 0;
        for (r, time) in times.iter_mut().enumerate() {
            let offset = TaskPath::row(offsets, start + r);
            let (value, code) = match p.plan_time(path, &offset) {
                Ok(t) => (t, ErrorCode::Ok),
                Err(error) => match codes {
                    None => {
                        let input = Some(Input::new("offset", &offset));
                        return Err(BatchError { index: start + r, input, error });
                    }
                    Some(_) => (f64::NAN, error.code()),
                },
            };
            *time = value;
            if let Some(c) = codes.as_deref_mut() {
                c[r] = code as u8;
                failed += usize::from(code != ErrorCode::Ok);
            }
        }
        Ok(failed)
    };
    #[cfg(feature = "parallel")]
    if k > 1 && rayon::current_num_threads() > 1 {
        use rayon::prelude::*;
        let chunk = k.div_ceil(4 * rayon::current_num_threads()).max(1);
        let code_chunks: Vec<Option<&mut [u8]>> = match codes.as_deref_mut() {
            Some(c) => c.chunks_mut(chunk).map(Some).collect(),
            None => (0..k.div_ceil(chunk)).map(|_| None).collect(),
        };
        return times
            .par_chunks_mut(chunk)
            .zip(code_chunks)
            .enumerate()
            .map(|(c, (t, codes))| run(c * chunk, t, codes))
            .reduce(
                || Ok(0),
                |a, b| match (a, b) {
                    (Err(x), Err(y)) => Err(if x.index <= y.index { x } else { y }),
                    (Err(x), _) | (_, Err(x)) => Err(x),
                    (Ok(x), Ok(y)) => Ok(x + y),
                },
            );
    }
    run(0, times, codes)
}
