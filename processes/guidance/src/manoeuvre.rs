//! COLREG manoeuvres planned from the predicted closest approach, and the shaping that keeps
//! the reference continuous. Pure functions of the present relative states: constant
//! velocities, the own ship sailing a candidate heading and speed at once.
//!
//! - [`plan_give_way`]: the give-way action (rules 8, 14, 15, 16): of the starboard turns from
//!   the course held when the action began, at least `min_turn` (readily apparent), or a speed
//!   change to half the plan or less without a turn, the cheapest that passes every ship the
//!   boat gives way to at its clearance, every other classified ship at `min_cpa_m`, and keeps
//!   off the nearby hazards over a look-ahead; never a smaller turn than the one already made
//!   (no port turn back while the action lasts).
//! - [`overtake_heading`]: overtaking (rule 13) along a line parallel to the target's course
//!   at a fixed lateral offset, approached like LOS approaches a path, so that the boat runs
//!   beside the target at a steady distance instead of weaving in its field.
//! - [`RateLimiter`]: the heading and surge references move at bounded rates, so that a
//!   mode change or a new plan blends over seconds instead of stepping.

use fairway_model::geometry::{cpa, wrap_pi};

/// A heading and a speed to sail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Manoeuvre {
    /// Heading \[rad\].
    pub heading_rad: f64,
    /// Surge \[m/s\].
    pub surge_mps: f64,
}

impl Manoeuvre {
    fn velocity(&self) -> [f64; 2] {
        [
            self.surge_mps * self.heading_rad.cos(),
            self.surge_mps * self.heading_rad.sin(),
        ]
    }
}

/// A ship a manoeuvre must pass clear.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constraint {
    /// Target minus own position \[m\].
    pub rel: [f64; 2],
    /// Target velocity \[m/s\].
    pub velocity: [f64; 2],
    /// Distance to pass it at \[m\].
    pub clearance_m: f64,
}

impl Constraint {
    /// Time to the closest approach (0 once opening) \[s\] and its distance \[m\] if the own
    /// ship sails `m`.
    pub fn cpa_under(&self, m: &Manoeuvre) -> (f64, f64) {
        let v = m.velocity();
        cpa(self.rel, [self.velocity[0] - v[0], self.velocity[1] - v[1]])
    }

    /// Sailing `m` passes it at `fraction` of its clearance or more, or opens the range.
    pub fn cleared_by(&self, m: &Manoeuvre, fraction: f64) -> bool {
        let (t, d) = self.cpa_under(m);
        t <= 0.0 || d >= fraction * self.clearance_m
    }
}

/// Hazards a planned manoeuvre keeps off: the grounding points guidance gets, and how far
/// ahead and how wide.
#[derive(Debug, Clone, Copy)]
pub struct Hazards<'a> {
    /// The own ship's position \[m\].
    pub own_position: [f64; 2],
    /// Closest points of the nearby hazards \[m\].
    pub points: &'a [[f64; 2]],
    /// Look-ahead of the check \[s\].
    pub look_ahead_s: f64,
    /// Distance the straight run keeps from every point \[m\].
    pub margin_m: f64,
}

impl Hazards<'_> {
    /// The straight run of `m` over the look-ahead keeps the margin from every point.
    fn kept_off(&self, m: &Manoeuvre) -> bool {
        let v = m.velocity();
        let a = self.own_position;
        let b = [
            a[0] + v[0] * self.look_ahead_s,
            a[1] + v[1] * self.look_ahead_s,
        ];
        self.points
            .iter()
            .all(|p| distance_to_segment(*p, a, b) >= self.margin_m)
    }
}

fn distance_to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let s = if len2 > 0.0 {
        (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - s * ab[0]).hypot(p[1] - a[1] - s * ab[1])
}

/// What [`plan_give_way`] chooses from.
#[derive(Debug, Clone, Copy)]
pub struct GiveWayPlan<'a> {
    /// Course held when the action began \[rad\].
    pub course_held_rad: f64,
    /// The speed plan \[m/s\].
    pub speed_mps: f64,
    /// Smallest turn that counts as an action \[rad\].
    pub min_turn_rad: f64,
    /// The starboard turn the action has made so far \[rad\]; the plan turns no less.
    pub turned_rad: f64,
    /// Ships the boat gives way to.
    pub give_way: &'a [Constraint],
    /// Every other classified ship.
    pub others: &'a [Constraint],
    /// Hazards to keep off.
    pub hazards: Hazards<'a>,
}

/// Steps of the turns considered \[deg\], up to [`MAX_TURN_DEG`].
const TURN_STEP_DEG: f64 = 5.0;

/// Largest starboard turn of a give-way action \[deg\]: beyond it the boat would run away
/// from its path rather than round the target.
const MAX_TURN_DEG: f64 = 150.0;

/// Speeds considered, as fractions of the plan.
const SPEED_FRACTIONS: [f64; 4] = [1.0, 0.75, 0.5, 0.25];

/// Without a turn, a speed change is readily apparent at this fraction of the plan or less.
const CLEAR_SPEED_FRACTION: f64 = 0.5;

/// The give-way action (see the module docs) and its turn \[rad\]. When nothing passes every
/// ship, the hazard check is dropped (the grounding field still acts); when still nothing
/// does, the candidate whose worst ship passes widest (relative to its clearance).
pub fn plan_give_way(plan: &GiveWayPlan) -> (Manoeuvre, f64) {
    let u = plan.speed_mps.max(1e-9);
    let mut candidates = Vec::new();
    let steps = (MAX_TURN_DEG / TURN_STEP_DEG) as usize;
    for k in 0..=steps {
        let turn = (k as f64 * TURN_STEP_DEG).to_radians();
        if turn + 1e-9 < plan.turned_rad || (k > 0 && turn + 1e-9 < plan.min_turn_rad) {
            continue;
        }
        for f in SPEED_FRACTIONS {
            if k == 0 && f > CLEAR_SPEED_FRACTION {
                continue;
            }
            let m = Manoeuvre {
                heading_rad: wrap_pi(plan.course_held_rad + turn),
                surge_mps: f * u,
            };
            candidates.push((turn / std::f64::consts::FRAC_PI_2 + (1.0 - f), turn, m));
        }
    }
    let clears = |m: &Manoeuvre| {
        plan.give_way.iter().all(|c| c.cleared_by(m, 1.0))
            && plan.others.iter().all(|c| c.cleared_by(m, 1.0))
    };
    let cheapest = |with_hazards: bool| {
        candidates
            .iter()
            .filter(|(_, _, m)| clears(m) && (!with_hazards || plan.hazards.kept_off(m)))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, turn, m)| (*m, *turn))
    };
    cheapest(true)
        .or_else(|| cheapest(false))
        .unwrap_or_else(|| {
            let worst = |m: &Manoeuvre| {
                plan.give_way
                    .iter()
                    .chain(plan.others)
                    .map(|c| {
                        let (t, d) = c.cpa_under(m);
                        if t <= 0.0 {
                            f64::INFINITY
                        } else {
                            d / c.clearance_m
                        }
                    })
                    .fold(f64::INFINITY, f64::min)
            };
            candidates
                .iter()
                .max_by(|a, b| worst(&a.2).total_cmp(&worst(&b.2)))
                .map_or(
                    (
                        Manoeuvre {
                            heading_rad: plan.course_held_rad,
                            surge_mps: u,
                        },
                        0.0,
                    ),
                    |(_, turn, m)| (*m, *turn),
                )
        })
}

/// Where the own ship is relative to a target's course line: along it (positive ahead of
/// the target) and across it (positive to the target's starboard) \[m\].
pub fn offset_from_target(rel: [f64; 2], v_target: [f64; 2]) -> (f64, f64) {
    let c = v_target[1].atan2(v_target[0]);
    let own = [-rel[0], -rel[1]];
    (
        own[0] * c.cos() + own[1] * c.sin(),
        -own[0] * c.sin() + own[1] * c.cos(),
    )
}

/// The heading that brings the own ship onto the line parallel to the target's course at
/// `side` (+1 starboard of the target, -1 port) times `offset_m`, approached over
/// `lookahead_m` as LOS approaches a path.
pub fn overtake_heading(
    rel: [f64; 2],
    v_target: [f64; 2],
    side: f64,
    offset_m: f64,
    lookahead_m: f64,
) -> f64 {
    let (_, across) = offset_from_target(rel, v_target);
    let c = v_target[1].atan2(v_target[0]);
    wrap_pi(c + ((side * offset_m - across) / lookahead_m.max(1.0)).atan())
}

/// Bounds the rates of the heading and surge references.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RateLimiter {
    /// Time, heading and surge of the last reference.
    last: Option<(f64, f64, f64)>,
}

impl RateLimiter {
    /// The reference at `t_s` moved from the last one towards `heading_rad` and `surge_mps`
    /// by at most `heading_rate_radps` and `surge_rate_mps2` times the time since (the
    /// heading the shorter way round). The first reference passes as it is.
    pub fn limit(
        &mut self,
        t_s: f64,
        heading_rad: f64,
        surge_mps: f64,
        heading_rate_radps: f64,
        surge_rate_mps2: f64,
    ) -> (f64, f64) {
        let out = match self.last {
            Some((t0, h0, u0)) if t_s >= t0 => {
                let dt = t_s - t0;
                let dh = wrap_pi(heading_rad - h0);
                let max_dh = heading_rate_radps * dt;
                let max_du = surge_rate_mps2 * dt;
                (
                    wrap_pi(h0 + dh.clamp(-max_dh, max_dh)),
                    u0 + (surge_mps - u0).clamp(-max_du, max_du),
                )
            }
            _ => (heading_rad, surge_mps),
        };
        if out.0.is_finite() && out.1.is_finite() {
            self.last = Some((t_s, out.0, out.1));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn no_hazards() -> Hazards<'static> {
        Hazards {
            own_position: [0.0; 2],
            points: &[],
            look_ahead_s: 60.0,
            margin_m: 100.0,
        }
    }

    #[test]
    fn a_head_on_ship_is_given_way_to_with_a_readily_apparent_starboard_turn() {
        // 1500 m ahead, reciprocal at 7 m/s, 10 m to starboard.
        let ship = Constraint {
            rel: [1500.0, 10.0],
            velocity: [-7.0, 0.0],
            clearance_m: 200.0,
        };
        let plan = GiveWayPlan {
            course_held_rad: 0.0,
            speed_mps: 7.0,
            min_turn_rad: 30f64.to_radians(),
            turned_rad: 0.0,
            give_way: &[ship],
            others: &[],
            hazards: no_hazards(),
        };
        let (m, turn) = plan_give_way(&plan);
        assert!(turn >= 30f64.to_radians() - 1e-9, "{turn}");
        assert!(m.heading_rad > 0.0, "starboard: {m:?}");
        assert!(ship.cleared_by(&m, 1.0));
        // Never less than the turn already made.
        let (_, again) = plan_give_way(&GiveWayPlan {
            turned_rad: 60f64.to_radians(),
            ..plan
        });
        assert!(again >= 60f64.to_radians() - 1e-9);
        // A hazard right on the starboard side pushes the plan to a larger turn or a slowdown.
        let points = [[600.0, 400.0], [300.0, 200.0]];
        let hazards = Hazards {
            points: &points,
            ..no_hazards()
        };
        let (h, _) = plan_give_way(&GiveWayPlan { hazards, ..plan });
        assert!(hazards.kept_off(&h), "{h:?}");
    }

    #[test]
    fn the_overtaking_line_is_parallel_to_the_target_at_the_offset() {
        // Target 300 m ahead on the same course North; the own ship on its track.
        let v = [3.0, 0.0];
        let h = overtake_heading([300.0, 0.0], v, 1.0, 200.0, 150.0);
        assert!(h > 0.0, "towards starboard: {h}");
        // On the line: parallel to the target.
        let on_line = overtake_heading([0.0, -200.0], v, 1.0, 200.0, 150.0);
        assert!(on_line.abs() < 1e-12, "{on_line}");
        assert_eq!(offset_from_target([0.0, -200.0], v), (0.0, 200.0));
        let (along, _) = offset_from_target([-250.0, -200.0], v);
        assert_eq!(along, 250.0);
    }

    #[test]
    fn the_reference_moves_at_bounded_rates_the_short_way_round() {
        let mut r = RateLimiter::default();
        assert_eq!(r.limit(0.0, 3.0, 7.0, 0.1, 1.0), (3.0, 7.0));
        let (h, u) = r.limit(0.1, -3.0, 0.0, 0.1, 1.0);
        // From 3 rad to -3 rad the short way is through pi: +0.01 rad.
        assert!(
            (h - 3.01).abs() < 1e-12 && (u - 6.9).abs() < 1e-12,
            "{h} {u}"
        );
        let (h, u) = r.limit(100.0, -3.0, 0.0, 0.1, 1.0);
        assert_eq!((h, u), (-3.0, 0.0));
    }
}
