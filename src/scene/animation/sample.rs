//! A channel's value at a time, as glTF 2.0 defines it (3.11.2 and Appendix C): clamped to the
//! channel's own first and last keyframes, STEP holding each keyframe until the next, LINEAR
//! interpolating (rotations by slerp along the shorter arc), CUBICSPLINE the Hermite spline
//! through the values with the file's in- and out-tangents scaled by the keyframe gap.
//! Rotations are normalised after, as the spec asks of every interpolation.

use crate::assets::gltf::{Interpolation, Keyframes};

/// The keyframe interval `t` lies in: `(k, s)` with `times[k] <= t < times[k + 1]` and `s` the
/// fraction through it; `s` is 0 at or before the first keyframe and at or after the last
/// (then `k` is that keyframe and there is no next).
fn interval(times: &[f32], t: f32) -> (usize, f32) {
    let n = times.len();
    if n < 2 || t.is_nan() || t <= times[0] {
        return (0, 0.0);
    }
    if t >= times[n - 1] {
        return (n - 1, 0.0);
    }
    // The first keyframe after t, at least 1 and at most n - 1 here.
    let next = times.partition_point(|&x| x <= t);
    let k = next - 1;
    let s = (t - times[k]) / (times[next] - times[k]);
    (k, s.clamp(0.0, 1.0))
}

/// Writes the channel's value at time `t` (seconds, the channel's own clock) into `out`
/// (`keyframes.components` floats). `rotation` marks a quaternion channel: slerp for LINEAR
/// and a normalised result.
pub fn sample(keys: &Keyframes, t: f32, rotation: bool, out: &mut [f32]) {
    let c = keys.components;
    let out = &mut out[..c];
    let (k, s) = interval(&keys.times, t);
    let cubic = keys.interpolation == Interpolation::CubicSpline;
    // The value of keyframe i (the middle of the triple for CUBICSPLINE).
    let value = |i: usize| {
        if cubic {
            &keys.values[(3 * i + 1) * c..(3 * i + 2) * c]
        } else {
            &keys.values[i * c..(i + 1) * c]
        }
    };
    let last = keys.times.len().saturating_sub(1);
    if s == 0.0 || k >= last || keys.interpolation == Interpolation::Step {
        out.copy_from_slice(value(k));
    } else {
        match keys.interpolation {
            Interpolation::Step => unreachable!("handled above"),
            Interpolation::Linear if rotation => slerp(value(k), value(k + 1), s, out),
            Interpolation::Linear => {
                for ((o, a), b) in out.iter_mut().zip(value(k)).zip(value(k + 1)) {
                    *o = a + (b - a) * s;
                }
            }
            Interpolation::CubicSpline => {
                let gap = keys.times[k + 1] - keys.times[k];
                let out_tangent = &keys.values[(3 * k + 2) * c..(3 * k + 3) * c];
                let in_tangent = &keys.values[(3 * (k + 1)) * c..(3 * (k + 1) + 1) * c];
                let (s2, s3) = (s * s, s * s * s);
                let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
                let h10 = s3 - 2.0 * s2 + s;
                let h01 = -2.0 * s3 + 3.0 * s2;
                let h11 = s3 - s2;
                for i in 0..c {
                    out[i] = h00 * value(k)[i]
                        + h10 * gap * out_tangent[i]
                        + h01 * value(k + 1)[i]
                        + h11 * gap * in_tangent[i];
                }
            }
        }
    }
    if rotation {
        normalise(out);
    }
}

/// Spherical interpolation of unit quaternions along the shorter arc (the spec's Appendix C),
/// falling back to a normalised lerp when they are nearly parallel.
fn slerp(a: &[f32], b: &[f32], s: f32, out: &mut [f32]) {
    let mut dot: f32 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let sign = if dot < 0.0 { -1.0 } else { 1.0 };
    dot *= sign;
    let (wa, wb) = if dot > 0.9995 {
        (1.0 - s, s)
    } else {
        let theta = dot.clamp(-1.0, 1.0).acos();
        let sin = theta.sin();
        (((1.0 - s) * theta).sin() / sin, (s * theta).sin() / sin)
    };
    for i in 0..4 {
        out[i] = wa * a[i] + wb * sign * b[i];
    }
}

fn normalise(q: &mut [f32]) {
    let len = q.iter().map(|v| v * v).sum::<f32>().sqrt();
    if len > 1e-12 && len.is_finite() {
        q.iter_mut().for_each(|v| *v /= len);
    } else {
        q.copy_from_slice(&[0.0, 0.0, 0.0, 1.0][..q.len()]);
    }
}
