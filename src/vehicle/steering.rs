//! The steering input (docs/model.md): the inside (left) tire's angle over time and the
//! outside (right) tire's angle from Ackermann geometry.

use super::profile::{LaneReturn, ProfileSpec, TableSpec};
use super::spec::Ackermann;

/// A validated steering profile (angles in radians, times in seconds).
#[derive(Debug, Clone)]
pub struct Steering {
    profile: Profile,
    lead_in_s: f64,
    lead_out_s: f64,
    ackermann: Ackermann,
    /// t/L: static track over wheelbase, for the Ackermann relation.
    track_over_wheelbase: f64,
}

#[derive(Debug, Clone)]
enum Profile {
    Sine {
        amplitude: f64,
        period: f64,
        lane_return: LaneReturn,
    },
    Table {
        times: Vec<f64>,
        angles: Vec<f64>,
    },
}

impl Steering {
    /// Build from the (already validated) spec.
    pub fn new(
        profile: &ProfileSpec,
        lead_in_s: f64,
        lead_out_s: f64,
        ackermann: Ackermann,
        track_over_wheelbase: f64,
    ) -> Self {
        let profile = match profile {
            ProfileSpec::Sine(sine) => Profile::Sine {
                amplitude: sine.amplitude_deg.to_radians(),
                period: sine.period_s,
                lane_return: sine.lane_return,
            },
            ProfileSpec::Table(TableSpec { points }) => Profile::Table {
                times: points.iter().map(|p| p[0]).collect(),
                angles: points.iter().map(|p| p[1].to_radians()).collect(),
            },
        };
        Self {
            profile,
            lead_in_s,
            lead_out_s,
            ackermann,
            track_over_wheelbase,
        }
    }

    /// Total manoeuvre time: lead-in, the profile, lead-out \[s\].
    pub fn duration(&self) -> f64 {
        let profile = match &self.profile {
            Profile::Sine { period, .. } => 2.0 * period,
            Profile::Table { times, .. } => times.last().copied().unwrap_or(0.0),
        };
        self.lead_in_s + profile + self.lead_out_s
    }

    /// Inside (left) tire steer angle δ_i(t) \[rad\]; positive steers left.
    pub fn inside_angle(&self, t: f64) -> f64 {
        let tau = t - self.lead_in_s;
        match &self.profile {
            Profile::Sine {
                amplitude,
                period,
                lane_return,
            } => {
                if tau <= 0.0 || tau >= 2.0 * period {
                    0.0
                } else if tau < *period {
                    amplitude * (std::f64::consts::TAU * tau / period).sin()
                } else {
                    let sign = match lane_return {
                        LaneReturn::Mirrored => -1.0,
                        LaneReturn::Repeated => 1.0,
                    };
                    sign * amplitude * (std::f64::consts::TAU * (tau - period) / period).sin()
                }
            }
            Profile::Table { times, angles } => interpolate(times, angles, tau.max(0.0)),
        }
    }

    /// Outside (right) tire steer angle for the inside angle `inside` \[rad\].
    ///
    /// `geometric`: cot δ_o = cot δ_i + t/L, written as tan δ_o = tan δ_i/(1 + (t/L)·tan δ_i)
    /// so it is regular at δ_i = 0 and holds for both turn directions (the wheel on the inside
    /// of the current turn steers more). `odd`: the same formula for δ_i > 0, mirrored.
    /// `parallel`: δ_o = δ_i.
    pub fn outside_angle(&self, inside: f64) -> f64 {
        let tan_i = inside.tan();
        let k = self.track_over_wheelbase;
        match self.ackermann {
            Ackermann::Geometric => (tan_i / (1.0 + k * tan_i)).atan(),
            Ackermann::Odd => (tan_i / (1.0 + k * tan_i.abs())).atan(),
            Ackermann::Parallel => inside,
        }
    }
}

/// Linear interpolation in a strictly increasing table, clamped at both ends.
fn interpolate(times: &[f64], values: &[f64], t: f64) -> f64 {
    let n = times.len();
    if n == 0 {
        return 0.0;
    }
    if t <= times[0] {
        return values[0];
    }
    if t >= times[n - 1] {
        return values[n - 1];
    }
    let i = times.partition_point(|&x| x <= t) - 1;
    let w = (t - times[i]) / (times[i + 1] - times[i]);
    values[i] + w * (values[i + 1] - values[i])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::spec::SineSpec;

    fn paper() -> Steering {
        let profile = ProfileSpec::Sine(SineSpec {
            amplitude_deg: 10.8,
            period_s: 0.7,
            lane_return: LaneReturn::Mirrored,
        });
        Steering::new(&profile, 0.0, 0.0, Ackermann::Geometric, 1.4 / 2.6)
    }

    #[test]
    fn paper_profile_landmarks() {
        let s = paper();
        let deg = |t: f64| s.inside_angle(t).to_degrees();
        assert!((deg(0.175) - 10.8).abs() < 1e-12);
        assert!(deg(0.35).abs() < 1e-12);
        assert!((deg(0.525) + 10.8).abs() < 1e-12);
        // Mirrored lane return: first the right turn, then the left.
        assert!((deg(0.875) + 10.8).abs() < 1e-12);
        assert!((deg(1.225) - 10.8).abs() < 1e-12);
        assert_eq!(s.duration(), 1.4);
    }

    #[test]
    fn ackermann_matches_turn_geometry() {
        // Kinematic turn of radius R: tan δ_left = L/(R − t/2), tan δ_right = L/(R + t/2).
        let s = paper();
        for r in [8.0f64, -8.0, 30.0, -30.0] {
            let (l, t): (f64, f64) = (2.6, 1.4);
            let left = (l / (r - t / 2.0)).atan();
            let right = (l / (r + t / 2.0)).atan();
            assert!((s.outside_angle(left) - right).abs() < 1e-12, "R = {r}");
        }
    }

    #[test]
    fn table_interpolates_and_clamps() {
        let profile = ProfileSpec::Table(TableSpec {
            points: vec![[0.0, 0.0], [1.0, 10.0], [2.0, 0.0]],
        });
        let s = Steering::new(&profile, 0.5, 0.0, Ackermann::Geometric, 0.5);
        assert_eq!(s.inside_angle(0.2), 0.0);
        assert!((s.inside_angle(1.0).to_degrees() - 5.0).abs() < 1e-12);
        assert!((s.inside_angle(3.0)).abs() < 1e-15);
        assert_eq!(s.duration(), 2.5);
    }
}
