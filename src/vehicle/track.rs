//! Test tracks on the road plane: the ISO 3888-2 and ISO 3888-1 double-lane-change cone
//! layouts and a user path, with their cones, lane centreline and a smooth reference path,
//! and the cone-strike test of the vehicle's body rectangle.
//!
//! Road frame: x along the track (the entry gate starts at x = 0), y to the left, z up
//! (ISO 8855 at the start of the run); the vehicle enters along y = 0 heading +x.
//!
//! **Geometry** (vehicle width W, lanes as gates of given length and width):
//!
//! | | ISO 3888-2 (obstacle avoidance) | ISO 3888-1 (double lane change) |
//! |---|---|---|
//! | 1 entry lane | 12 m, 1.1·W + 0.25 m, centre y = 0 | 15 m, 1.1·W + 0.25 m, centre y = 0 |
//! | 2 transition | 13.5 m | 30 m |
//! | 3 side lane | 11 m, W + 1 m | 25 m, 1.2·W + 0.25 m |
//! | 4 transition | 12.5 m | 25 m |
//! | 5 exit lane | 12 m, 1.3·W + 0.25 m but ≥ 3 m | 15 m, 1.3·W + 0.25 m |
//!
//! Lateral offsets: ISO 3888-2's side lane lies 1 m beyond the entry lane (its right
//! boundary 1 m left of the entry lane's left boundary: centre w₁/2 + 1 + w₃/2); ISO
//! 3888-1's side lane has its right boundary 3.5 m left of the entry lane's centreline
//! (centre 3.5 + w₃/2). In both, the exit lane's right boundary is in line with the entry
//! lane's (centre (w₅ − w₁)/2). Cones: three per side of each lane, at its start, middle
//! and end, on its boundaries.
//!
//! # References
//! - Project Chrono, `src/demos/vehicle/test_rigs/demo_VEH_HMMWV_DoubleLaneChange.cpp`
//!   (R. Serban, R. Gericke, 2019), class `ISO3888_Wrapper`: gate lengths, widths, lateral
//!   offsets and cone positions of ISO 3888-1 and ISO 3888-2 as used here (Chrono fixes the
//!   ISO 3888-2 exit lane at 3 m; the standard's 1.3·W + 0.25 m, at least 3 m, is used here,
//!   which is 3 m for any W below 2.115 m).
//! - ISO 3888-2:2011, *Passenger cars — Test track for a severe lane-change manoeuvre —
//!   Part 2: Obstacle avoidance*; ISO 3888-1:2018, *Part 1: Double lane-change*.
//! - docs/model.md (lane widths and the 1 m offset of lane 3).

/// One lane of cones (a gate): where it starts, how long and wide it is, where its centre is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lane {
    /// Start of the lane along the track \[m\].
    pub x_start_m: f64,
    /// Length \[m\].
    pub length_m: f64,
    /// Width between the cone lines \[m\].
    pub width_m: f64,
    /// Lateral position of its centreline \[m\], positive left.
    pub centre_y_m: f64,
}

impl Lane {
    /// End of the lane \[m\].
    pub fn x_end_m(&self) -> f64 {
        self.x_start_m + self.length_m
    }
}

/// One cone: its position on the road \[m\] and the lane and side it marks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cone {
    /// Position (x, y) \[m\].
    pub position_m: [f64; 2],
    /// Index of its lane.
    pub lane: usize,
    /// Whether it is on the left boundary of its lane.
    pub is_left: bool,
}

/// Which track.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackKind {
    /// ISO 3888-2, severe lane change (obstacle avoidance).
    Iso3888_2,
    /// ISO 3888-1, double lane change.
    Iso3888_1,
    /// A user polyline, no cones.
    Path,
}

/// A validated track: lanes and cones (none for a user path) and the reference path.
#[derive(Debug, Clone)]
pub struct Track {
    /// Which track.
    pub kind: TrackKind,
    /// The lanes, in order along x (empty for a user path).
    pub lanes: Vec<Lane>,
    /// The cones.
    pub cones: Vec<Cone>,
    /// Lane centreline (x strictly increasing) \[m\]: start and end of each lane at its
    /// centre for a coned track, the user's polyline for a path.
    pub centreline: Vec<[f64; 2]>,
    /// Aim points of the reference path \[m\]: the entry lane's start and end, the side
    /// lane's middle and the exit lane's start and end at their centres for a coned track
    /// (the side lane is too short for the path to settle in it at test speeds); the
    /// polyline for a user path.
    pub aim_points: Vec<[f64; 2]>,
    /// Whether the reference blends the centreline's lanes smoothly (coned tracks) or
    /// interpolates it linearly (user path).
    smooth: bool,
}

/// Lane width of the ISO 3888-2 exit lane: 1.3·W + 0.25 m but at least 3 m.
fn iso3888_2_exit_width(w: f64) -> f64 {
    (1.3 * w + 0.25).max(3.0)
}

impl Track {
    /// The ISO 3888-2 track for vehicle width `w` \[m\]; `left_turn`: the side lane is to the
    /// left (the standard's layout; `false` mirrors it).
    pub fn iso3888_2(w: f64, left_turn: bool) -> Self {
        let w1 = 1.1 * w + 0.25;
        let w3 = w + 1.0;
        let w5 = iso3888_2_exit_width(w);
        let offsets = [0.0, 0.5 * w1 + 1.0 + 0.5 * w3, 0.5 * (w5 - w1)];
        Self::coned(
            TrackKind::Iso3888_2,
            [12.0, 11.0, 12.0],
            [13.5, 12.5],
            [w1, w3, w5],
            offsets,
            left_turn,
        )
    }

    /// The ISO 3888-1 track for vehicle width `w` \[m\].
    pub fn iso3888_1(w: f64, left_turn: bool) -> Self {
        let w1 = 1.1 * w + 0.25;
        let w3 = 1.2 * w + 0.25;
        let w5 = 1.3 * w + 0.25;
        let offsets = [0.0, 3.5 + 0.5 * w3, 0.5 * (w5 - w1)];
        Self::coned(
            TrackKind::Iso3888_1,
            [15.0, 25.0, 15.0],
            [30.0, 25.0],
            [w1, w3, w5],
            offsets,
            left_turn,
        )
    }

    fn coned(
        kind: TrackKind,
        lengths: [f64; 3],
        gaps: [f64; 2],
        widths: [f64; 3],
        offsets: [f64; 3],
        left_turn: bool,
    ) -> Self {
        let sign = if left_turn { 1.0 } else { -1.0 };
        let mut lanes = Vec::with_capacity(3);
        let mut x = 0.0;
        for i in 0..3 {
            lanes.push(Lane {
                x_start_m: x,
                length_m: lengths[i],
                width_m: widths[i],
                centre_y_m: sign * offsets[i],
            });
            x += lengths[i] + if i < 2 { gaps[i] } else { 0.0 };
        }
        let mut cones = Vec::with_capacity(18);
        let mut centreline = Vec::with_capacity(6);
        for (i, lane) in lanes.iter().enumerate() {
            for is_left in [true, false] {
                let y = lane.centre_y_m + if is_left { 0.5 } else { -0.5 } * lane.width_m;
                for f in [0.0, 0.5, 1.0] {
                    cones.push(Cone {
                        position_m: [lane.x_start_m + f * lane.length_m, y],
                        lane: i,
                        is_left,
                    });
                }
            }
            centreline.push([lane.x_start_m, lane.centre_y_m]);
            centreline.push([lane.x_end_m(), lane.centre_y_m]);
        }
        let side = lanes[1];
        let aim_points = vec![
            centreline[0],
            centreline[1],
            [side.x_start_m + 0.5 * side.length_m, side.centre_y_m],
            centreline[4],
            centreline[5],
        ];
        Self {
            kind,
            lanes,
            cones,
            centreline,
            aim_points,
            smooth: true,
        }
    }

    /// A user path through the points (x strictly increasing, checked by the caller),
    /// interpolated linearly; no cones.
    pub fn path(points: &[[f64; 2]]) -> Self {
        Self {
            kind: TrackKind::Path,
            lanes: Vec::new(),
            cones: Vec::new(),
            centreline: points.to_vec(),
            aim_points: points.to_vec(),
            smooth: false,
        }
    }

    /// Where the track ends along x \[m\] (the last lane's end or the path's last point).
    pub fn end_x_m(&self) -> f64 {
        self.centreline.last().map_or(0.0, |p| p[0])
    }

    /// Lateral position of the reference path at `x` \[m\]. Coned tracks: the aim points
    /// joined by the quintic smoothstep y = y₀ + (y₁ − y₀)·(10s³ − 15s⁴ + 6s⁵), s the
    /// fraction of the interval (zero slope and curvature at every aim point, so the path is
    /// straight along the entry and exit lanes and peaks in the middle of the side lane;
    /// peak slope 1.875·Δy/Δx, peak curvature 5.77·Δy/Δx²). User path: linear interpolation.
    /// Constant beyond both ends.
    pub fn reference_y(&self, x: f64) -> f64 {
        let pts = &self.aim_points;
        let Some(first) = pts.first() else {
            return 0.0;
        };
        if x <= first[0] {
            return first[1];
        }
        let last = pts[pts.len() - 1];
        if x >= last[0] {
            return last[1];
        }
        let i = pts.partition_point(|p| p[0] <= x) - 1;
        let (a, b) = (pts[i], pts[i + 1]);
        let s = (x - a[0]) / (b[0] - a[0]);
        let w = if self.smooth {
            s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
        } else {
            s
        };
        a[1] + w * (b[1] - a[1])
    }
}

/// The vehicle's body as a rectangle in the chassis's yaw frame, relative to the reference
/// point P (x forward, y left) \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyRect {
    /// Front of the body ahead of P \[m\].
    pub front_m: f64,
    /// Rear of the body behind P \[m\] (positive).
    pub rear_m: f64,
    /// Half the body width \[m\].
    pub half_width_m: f64,
}

/// A planar pose of the reference point P: position (x, y) \[m\] and heading ψ \[rad\].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// Position along the track \[m\].
    pub x_m: f64,
    /// Lateral position \[m\].
    pub y_m: f64,
    /// Heading from +x, positive to the left \[rad\].
    pub heading_rad: f64,
}

impl BodyRect {
    /// Whether the point `p` (a cone, taken as a point) is inside the body at `pose`
    /// (boundary included).
    pub fn contains(&self, pose: &Pose, p: [f64; 2]) -> bool {
        let (s, c) = pose.heading_rad.sin_cos();
        let (dx, dy) = (p[0] - pose.x_m, p[1] - pose.y_m);
        let along = c * dx + s * dy;
        let across = -s * dx + c * dy;
        along <= self.front_m && along >= -self.rear_m && across.abs() <= self.half_width_m
    }

    /// The body's corners at `pose` (front left, front right, rear right, rear left) \[m\].
    pub fn corners(&self, pose: &Pose) -> [[f64; 2]; 4] {
        let (s, c) = pose.heading_rad.sin_cos();
        let at = |a: f64, b: f64| [pose.x_m + c * a - s * b, pose.y_m + s * a + c * b];
        let (f, r, h) = (self.front_m, -self.rear_m, self.half_width_m);
        [at(f, h), at(f, -h), at(r, -h), at(r, h)]
    }
}

/// Which cones the body strikes over a sequence of poses (one flag per cone of `track`).
pub fn cones_struck<'a>(
    track: &Track,
    body: &BodyRect,
    poses: impl IntoIterator<Item = &'a Pose>,
) -> Vec<bool> {
    let mut struck = vec![false; track.cones.len()];
    for pose in poses {
        strike(track, body, pose, &mut struck);
    }
    struck
}

/// Mark the cones the body touches at one pose.
pub fn strike(track: &Track, body: &BodyRect, pose: &Pose, struck: &mut [bool]) {
    let reach = body.front_m.max(body.rear_m) + body.half_width_m;
    for (cone, hit) in track.cones.iter().zip(struck.iter_mut()) {
        if !*hit
            && (cone.position_m[0] - pose.x_m).abs() <= reach
            && body.contains(pose, cone.position_m)
        {
            *hit = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothstep_reference_is_continuous() {
        let t = Track::iso3888_2(1.762, true);
        let mut prev = t.reference_y(-1.0);
        let mut x = -1.0;
        while x < 70.0 {
            x += 0.01;
            let y = t.reference_y(x);
            assert!((y - prev).abs() < 0.01 * 1.875 * 3.5 / 18.0 + 1e-9);
            prev = y;
        }
    }
}
