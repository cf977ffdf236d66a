//! COLREG situations and roles (method.md section 9), latched per target until the pair has
//! passed: classifying afresh every step flips the role mid-manoeuvre.

use fairway_model::geometry::{cpa, wrap_2pi};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Encounter type, from the own ship's point of view.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Situation {
    /// Rule 14: reciprocal courses.
    HeadOn,
    /// Rule 13: the own ship overtakes the target.
    Overtaking,
    /// Rule 13: the target overtakes the own ship.
    BeingOvertaken,
    /// Rule 15: target on the starboard side.
    CrossingGiveWay,
    /// Rule 15/17: target on the port side.
    CrossingStandOn,
}

/// What the rules ask of the own ship.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Role {
    /// Keep out of the way, early and substantially (rules 8, 16).
    GiveWay,
    /// Keep course and speed (rule 17a) until the other ship is not acting.
    StandOn,
}

impl Situation {
    /// The own ship's role.
    pub fn role(self) -> Role {
        match self {
            Self::HeadOn | Self::Overtaking | Self::CrossingGiveWay => Role::GiveWay,
            Self::BeingOvertaken | Self::CrossingStandOn => Role::StandOn,
        }
    }
}

/// Angle limits of the classifier \[rad\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClassifierLimits {
    /// Head-on when both relative bearings are within this of the bow (DNV: 5 to 13 deg).
    pub head_on_rad: f64,
    /// The overtaken ship sees the other abaft this on either side (112.5 deg).
    pub abaft_beam_rad: f64,
    /// ... and the overtaking ship sees it within this of its bow (67.5 deg).
    pub overtaking_bow_rad: f64,
}

impl Default for ClassifierLimits {
    fn default() -> Self {
        Self {
            head_on_rad: 13f64.to_radians(),
            abaft_beam_rad: 112.5f64.to_radians(),
            overtaking_bow_rad: 67.5f64.to_radians(),
        }
    }
}

/// A ship for classification: position (N, E) \[m\], course \[rad\], speed over ground \[m/s\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    /// Position \[m\].
    pub position: [f64; 2],
    /// Course over ground \[rad\].
    pub course_rad: f64,
    /// Speed over ground \[m/s\].
    pub speed_mps: f64,
}

impl Kinematics {
    /// Velocity (N, E) \[m/s\].
    pub fn velocity(&self) -> [f64; 2] {
        [
            self.speed_mps * self.course_rad.cos(),
            self.speed_mps * self.course_rad.sin(),
        ]
    }
}

/// Bearing of `to` from `from`'s bow, in [0, 2 pi).
fn relative_bearing(from: &Kinematics, to: [f64; 2]) -> f64 {
    let b = (to[1] - from.position[1]).atan2(to[0] - from.position[0]);
    wrap_2pi(b - from.course_rad)
}

/// Within `limit` of the bow, either side.
fn near_bow(b: f64, limit: f64) -> bool {
    b <= limit || b >= std::f64::consts::TAU - limit
}

/// Classifies an encounter (DNV's rules as method.md gives them).
pub fn classify(own: &Kinematics, target: &Kinematics, lim: &ClassifierLimits) -> Situation {
    let beta = relative_bearing(own, target.position);
    let alpha = relative_bearing(target, own.position);
    let abaft = |b: f64| b > lim.abaft_beam_rad && b < std::f64::consts::TAU - lim.abaft_beam_rad;
    if near_bow(beta, lim.head_on_rad) && near_bow(alpha, lim.head_on_rad) {
        Situation::HeadOn
    } else if abaft(alpha)
        && near_bow(beta, lim.overtaking_bow_rad)
        && own.speed_mps > target.speed_mps
    {
        Situation::Overtaking
    } else if abaft(beta)
        && near_bow(alpha, lim.overtaking_bow_rad)
        && target.speed_mps > own.speed_mps
    {
        Situation::BeingOvertaken
    } else if beta < lim.abaft_beam_rad {
        Situation::CrossingGiveWay
    } else {
        Situation::CrossingStandOn
    }
}

/// A latched encounter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Encounter {
    /// The situation, fixed at detection.
    pub situation: Situation,
    /// When it was latched \[s\].
    pub since_s: f64,
}

/// A pair closing slower than this is no encounter (two ships at rest, or one waiting at its
/// last waypoint: a tracker's velocity of a ship at rest is off by some tenths of a m/s)
/// \[m/s\].
pub const MIN_CLOSING_SPEED_MPS: f64 = 1.0;

/// Latches one situation per target from the moment it comes within `range_m`, closing at at
/// least [`MIN_CLOSING_SPEED_MPS`], until the pair has passed (closest approach behind them)
/// and opened to `release_m` beyond the closest range seen in the encounter. Opening only by
/// that much beyond the closest range, not beyond `release_m` from the own ship: a give-way
/// turn for another ship opens the range for a while, and the situation released then was
/// classified afresh (and differently) once the boat turned back.
#[derive(Debug, Clone, Default)]
pub struct ColregTracker {
    /// The encounter and the closest range seen in it \[m\].
    encounters: BTreeMap<u32, (Encounter, f64)>,
    limits: ClassifierLimits,
    range_m: f64,
    release_m: f64,
}

impl ColregTracker {
    /// A tracker classifying within `range_m` and releasing, once passed, when the range has
    /// opened `release_m` beyond the closest seen.
    pub fn new(limits: ClassifierLimits, range_m: f64, release_m: f64) -> Self {
        Self {
            encounters: BTreeMap::new(),
            limits,
            range_m,
            release_m,
        }
    }

    /// Updates the latch of target `id` and returns its encounter, if any.
    pub fn update(
        &mut self,
        t_s: f64,
        id: u32,
        own: &Kinematics,
        target: &Kinematics,
    ) -> Option<Encounter> {
        let (range_m, release_m) = (self.range_m, self.release_m);
        let rel = [
            target.position[0] - own.position[0],
            target.position[1] - own.position[1],
        ];
        let dist = rel[0].hypot(rel[1]);
        let v_rel = [
            target.velocity()[0] - own.velocity()[0],
            target.velocity()[1] - own.velocity()[1],
        ];
        let (tcpa_s, _) = cpa(rel, v_rel);
        let passed = tcpa_s <= 0.0;
        let closing_mps = -(rel[0] * v_rel[0] + rel[1] * v_rel[1]) / dist.max(1e-9);
        match self.encounters.get_mut(&id) {
            Some((_, closest)) if passed && dist > *closest + release_m => {
                self.encounters.remove(&id);
                None
            }
            Some((e, closest)) => {
                *closest = closest.min(dist);
                Some(*e)
            }
            None if dist <= range_m && !passed && closing_mps >= MIN_CLOSING_SPEED_MPS => {
                let e = Encounter {
                    situation: classify(own, target, &self.limits),
                    since_s: t_s,
                };
                self.encounters.insert(id, (e, dist));
                Some(e)
            }
            None => None,
        }
    }

    /// Forgets targets no longer tracked.
    pub fn retain(&mut self, mut keep: impl FnMut(u32) -> bool) {
        self.encounters.retain(|id, _| keep(*id));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ship(n: f64, e: f64, course_deg: f64, speed: f64) -> Kinematics {
        Kinematics {
            position: [n, e],
            course_rad: course_deg.to_radians(),
            speed_mps: speed,
        }
    }

    #[test]
    fn the_paper_scenarios_classify_as_the_rules_say() {
        let lim = ClassifierLimits::default();
        let os = ship(0.0, 0.0, 0.0, 7.0);
        // Head-on: ahead, reciprocal course.
        assert_eq!(
            classify(&os, &ship(1000.0, 20.0, 180.0, 7.0), &lim),
            Situation::HeadOn
        );
        // Crossing from starboard (scenario 2): give way.
        let ts = ship(1000.0, 1000.0, 270.0, 7.0);
        assert_eq!(classify(&os, &ts, &lim), Situation::CrossingGiveWay);
        assert_eq!(classify(&os, &ts, &lim).role(), Role::GiveWay);
        // Crossing from port: stand on.
        let ts = ship(1000.0, -1000.0, 90.0, 7.0);
        assert_eq!(classify(&os, &ts, &lim).role(), Role::StandOn);
        // Overtaking a slower ship ahead on the same course (scenario 3).
        assert_eq!(
            classify(&os, &ship(500.0, 10.0, 0.0, 3.0), &lim),
            Situation::Overtaking
        );
        // A faster ship from astern overtakes us.
        assert_eq!(
            classify(&os, &ship(-500.0, 10.0, 0.0, 9.0), &lim),
            Situation::BeingOvertaken
        );
    }

    #[test]
    fn the_situation_is_latched_until_the_pair_has_passed() {
        let lim = ClassifierLimits::default();
        let mut tracker = ColregTracker::new(lim, 1500.0, 300.0);
        let os = ship(0.0, 0.0, 0.0, 7.0);
        let far = ship(3000.0, 3000.0, 270.0, 7.0);
        assert!(tracker.update(0.0, 1, &os, &far).is_none(), "out of range");
        let near = ship(1000.0, 1000.0, 270.0, 7.0);
        let e = tracker.update(1.0, 1, &os, &near).unwrap();
        assert_eq!(e.situation, Situation::CrossingGiveWay);
        // Mid-manoeuvre the geometry looks like something else: the latch holds.
        let turned = Kinematics {
            course_rad: 60f64.to_radians(),
            ..os
        };
        let ahead = ship(300.0, 50.0, 200.0, 7.0);
        assert_eq!(
            tracker.update(2.0, 1, &turned, &ahead).unwrap().situation,
            Situation::CrossingGiveWay
        );
        // Opening for a while (turned away for another ship), but not by 300 m beyond the
        // closest range seen (304 m): still latched.
        let away = Kinematics {
            course_rad: 150f64.to_radians(),
            ..os
        };
        let aside = ship(450.0, 200.0, 270.0, 7.0);
        assert!(tracker.update(2.5, 1, &away, &aside).is_some());
        // Passed and opened: released.
        let behind = ship(-500.0, -400.0, 270.0, 7.0);
        assert!(tracker.update(3.0, 1, &os, &behind).is_none());
        // Two ships all but at rest within range are no encounter.
        let waiting = ship(800.0, 0.0, 180.0, 0.1);
        let stopped = Kinematics {
            speed_mps: 0.2,
            ..os
        };
        assert!(tracker.update(4.0, 2, &stopped, &waiting).is_none());
    }
}
