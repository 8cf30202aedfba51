//! The errors' messages: each cause in words, with its numbers printed for people ([`Num`]).

use core::fmt;

use super::{Cause, Error, ErrorOf, Limb, Located, Place};

/// A number printed for people: at most 6 significant digits, in scientific notation when
/// very small or very large (`2.77556e-17`, not `0.000000000000000027755575615628914`).
#[derive(Clone, Copy, Debug)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v == 0.0 || !v.is_finite() {
            return write!(f, "{v}");
        }
        let mut buf = Buf { bytes: [0; 40], len: 0 };
        // where the exponent starts (the end for fixed notation)
        let exponent = if (1e-4..1e6).contains(&a) {
            let decimals = (5 - num_traits::Float::floor(num_traits::Float::log10(a)) as i32).max(0) as usize;
            fmt::Write::write_fmt(&mut buf, format_args!("{v:.decimals$}"))?;
            buf.len
        } else {
            fmt::Write::write_fmt(&mut buf, format_args!("{v:.5e}"))?;
            buf.bytes[..buf.len].iter().position(|&b| b == b'e').unwrap_or(buf.len)
        };
        // trailing zeros of the mantissa (and a trailing point) go
        let mut end = exponent;
        if buf.bytes[..end].contains(&b'.') {
            while buf.bytes[end - 1] == b'0' {
                end -= 1;
            }
            if buf.bytes[end - 1] == b'.' {
                end -= 1;
            }
        }
        let text = |r: core::ops::Range<usize>| core::str::from_utf8(&buf.bytes[r]).map_err(|_| fmt::Error);
        f.write_str(text(0..end)?)?;
        f.write_str(text(exponent..buf.len)?)
    }
}

/// A small stack buffer for [`Num`] (no allocation, so that `no_std` builds format too).
struct Buf {
    bytes: [u8; 40],
    len: usize,
}

impl fmt::Write for Buf {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        if end > self.bytes.len() {
            return Err(fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// Actuators' effort units, for the messages.
const UNITS: [&str; 3] = ["N", "N m", "N m"];

impl fmt::Display for Cause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use ErrorOf as Error;
        match *self {
            Error::InvalidParameter { name, value, requirement } => {
                write!(f, "parameter {name} = {} must be {requirement}", Num(value))
            }
            Error::CannotAssemble { gap, a2 } => write!(
                f,
                "geometry cannot be assembled: |L - l| - a1 = {} m >= a2 = {} m",
                Num(gap),
                Num(a2)
            ),
            Error::NonFinite { argument, component, value } => {
                write!(f, "{argument}[{component}] = {value} is not finite")
            }
            Error::NonFiniteResult { quantity } => {
                write!(f, "{quantity} is not finite: the inputs are too large for double precision")
            }
            Error::OutOfWorkspace { limb, excess } => match limb {
                Limb::Central => write!(
                    f,
                    "outside the workspace: the parallelogram needs |x2| < a5 (|x2| - a5 = {} m)",
                    Num(excess)
                ),
                _ => write!(
                    f,
                    "outside the workspace: eq. 1 has no real solution for the {} (short by {} m²)",
                    match limb {
                        Limb::Left => "left limb (A, C, E)",
                        Limb::Right => "right limb (B, D, F)",
                        _ => "two RSS limbs",
                    },
                    Num(excess)
                ),
            },
            Error::OtherAssemblyMode { distance } => write!(
                f,
                "outside the workspace: x is reachable only in the other assembly mode, det Jx < 0 (the working-mode pose of those angles is {} m away)",
                Num(distance)
            ),
            Error::MassMatrixNotPositiveDefinite { det } => {
                write!(f, "singular configuration: the mass matrix is not positive definite (det M = {})", Num(det))
            }
            Error::Singular { kind, value, tol } => {
                write!(f, "singular configuration: |{}| = {} < tol = {}", kind.measure(), Num(value.abs()), Num(tol))
            }
            Error::TooFewWaypoints { count } => write!(f, "a path needs at least 2 waypoints, got {count}"),
            Error::CoincidentWaypoints { index, point } => {
                write!(f, "waypoints {index} and {} coincide at {} m", index + 1, Coordinates(point))
            }
            Error::SharpTurn { index, point, turn, max } => write!(
                f,
                "the path turns by {:.1} degrees at waypoint {index} {} m: more than {} degrees needs a stop there (split it into strokes)",
                turn.to_degrees(),
                Coordinates(point),
                Num(max.to_degrees()),
            ),
            Error::BlendTooLong { segment, radius, need, length } => write!(
                f,
                "corner blends of radius {} m need {} m of segment {segment} (waypoints {segment} to {}), which is {} m long: use a smaller radius",
                Num(radius),
                Num(need),
                segment + 1,
                Num(length),
            ),
            Error::StrokeGap { stroke, distance } => {
                write!(f, "stroke {stroke} starts {} m away from where stroke {} ends", Num(distance), stroke - 1)
            }
            Error::GridTooSmall { points, least } => {
                write!(f, "grid must be an integer >= {least} (an interval per segment and blend), got {points}")
            }
            Error::GridTooCoarse { radius, s0, s1, intervals, min, need } => write!(
                f,
                "the grid is too coarse for the corner radius {} m: the blend at s = {}..{} m gets {intervals:.1} grid intervals, fewer than {min}: use a grid of {need} points or more, or a larger radius",
                Num(radius),
                Num(s0),
                Num(s1),
            ),
            Error::CannotHold { at, joint, effort, limit } => write!(
                f,
                "tau_max[{joint}] = {} {u} cannot hold the robot still at {at}: gravity (and Coulomb friction) need |tau{}| = {} {u}",
                Num(limit),
                joint + 1,
                Num(effort),
                u = UNITS[joint],
            ),
            Error::CannotMove { at } => write!(f, "the limits allow no motion at {at}: raise them"),
            Error::Located(never) => match never {},
        }
    }
}

impl fmt::Display for Located {
    /// `sample i: q = (…): ` where the error has a sample and its input (a non-finite input
    /// names itself in the cause instead), `the path leaves the usable workspace at grid point
    /// i (…): ` where it has a grid point, then the cause.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Place { sample, input, point } = self.at;
        if let Some(i) = sample {
            write!(f, "sample {i}: ")?;
        }
        if let Some(input) = input.filter(|_| !matches!(self.cause, Cause::NonFinite { .. })) {
            write!(f, "{input}: ")?;
        }
        if let Some(p) = point {
            write!(f, "the path leaves the usable workspace at {p}: ")?;
        }
        write!(f, "{}", self.cause)
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Located(l) => write!(f, "{l}"),
            leaf => write!(f, "{}", leaf.cause()),
        }
    }
}

impl core::error::Error for Error {}
impl core::error::Error for Cause {}

/// "(x1, x2, x3)", each a [`Num`].
pub(super) struct Coordinates(pub(super) [f64; 3]);

impl fmt::Display for Coordinates {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [a, b, c] = self.0.map(Num);
        write!(f, "({a}, {b}, {c})")
    }
}
