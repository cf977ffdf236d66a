//! Guidance: LOS path following and the paper's artificial potential fields, turned into a
//! heading, a speed and a weight for the controllers.
//!
//! Inputs per step: the LOS course and speed plan, a list of tracks (the tracker's confirmed and
//! coasting ones) and a list of grounding points (the closest points of the nearby hazards,
//! nearest first); guidance holds no chart of its own. Output: the reference, and per track
//! its COLREG classification ([`EncounterStatus`]).
//!
//! Per step (section 3 of the paper, method.md section 3):
//! - every track within `d_safe` repels with F_i = eta (1/rho - 1/d_safe) (q - q_i) / rho^3,
//!   and so does every grounding point (the paper takes the closest only; the closest of
//!   distinct nearby hazards all push, so that between two shores the boat keeps off both);
//!   F = sum F_i, alpha = atan2(F_E, F_N);
//! - the closest of them at distance d_min decides the mode: within `r_safety` of a track,
//!   psi_des blends from psi_LOS towards alpha - gamma (the starboard tilt) with weight
//!   w = 1 - d_min / r_safety, and u_des from u_sp towards u_safety = u_sp / 2; within
//!   `r_grounding` of the closest grounding point the same without the tilt, towards
//!   u_grounding;
//! - angles are blended on the circle: psi_des = psi_LOS + w wrap(target - psi_LOS);
//! - `weight_mu` = |F| normalised by the field of one obstacle at `r_safety`, clamped to \[0, 1\]
//!   (with eta = 1 and metres, |F| is ~1e-6 at 100 m and useless as a raw weight).
//!
//! Beyond the paper, each with an off switch ([`GuidanceParams::colregs`],
//! [`GuidanceParams::predict_targets`]):
//! - COLREG roles ([`colreg`]): a stand-on target (crossing from port, being overtaken) exerts
//!   no field until it is within `stand_on_act_range_m` on a predicted CPA below `min_cpa_m`
//!   (rule 17: keep course and speed until the give-way ship is not acting); a give-way target
//!   acts from `give_way_range_m`, earlier than `r_safety`. When the closest acting target is
//!   one the boat gives way to, a blend that would turn it more than 90 deg to port towards
//!   alpha - gamma turns it to starboard instead, the long way round (rules 14 and 15: a
//!   give-way ship alters to starboard and does not cross ahead): where alpha - gamma lies
//!   nearly opposite psi_LOS, as for a ship crossing from starboard (scenario 2), the wrap on
//!   the circle otherwise flips between port and starboard from step to step. While
//!   overtaking (rule 13) the boat keeps its speed plan instead of slowing to u_safety:
//!   slowing would only keep it beside the target longer, with the target's field acting all
//!   the while.
//! - The stand-on action (rule 17(b)/(c), [`stand_on_action`]): once a stand-on target must be
//!   acted on, the boat leaves the field and takes the cheapest action that passes the target
//!   at 1.5 `min_cpa_m` under constant velocities, a turn to starboard from the course held
//!   (never to port) and, for a ship crossing from port, a slowdown to let it pass ahead; the
//!   action is held while it still passes at `min_cpa_m`, and kept until resuming the path
//!   passes the target at the clearance or opens the range. The paper's field, tilted by
//!   gamma and blended with a LOS heading that points back across the path, ran the boat
//!   beside the target (DECISIONS.md, "Guidance: the stand-on action").
//! - Sliding along hazards ([`GuidanceParams::slide_along_hazards`]): near a hazard the path
//!   leads into, the heading blends towards alpha tilted by gamma to one side instead of
//!   straight away from it, and that side is latched until the path leads away again
//!   ([`slide_heading`]), so the boat rounds an islet instead of stalling in the field's local
//!   minimum in front of it or beside it.
//! - Predicted targets: a track exerts its field only if, under constant velocities, the pair
//!   will come within reach at min(TCPA, `prediction_horizon_s`), and not once its closest
//!   approach is past (the pair is opening): no manoeuvres for ships that pass wide or have
//!   passed. How hard the boat reacts stays the paper's, from the present range.

pub mod colreg;
pub mod ports;

use colreg::{ClassifierLimits, ColregTracker, Kinematics, Role, Situation};
use fairway_model::geometry::{cpa, wrap_pi};
use serde::{Deserialize, Serialize};

/// Guidance parameters (from the scenario's `[guidance]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GuidanceParams {
    /// Repulsive coefficient eta (paper: 1).
    pub eta: f64,
    /// Range of the repulsive fields d_safe \[m\] (paper: the radar range, 2000 m).
    pub d_safe_m: f64,
    /// Collision-avoidance radius r_safety \[m\].
    pub r_safety_m: f64,
    /// Starboard tilt gamma \[rad\] (paper: pi/4).
    pub gamma_rad: f64,
    /// Speed near a target, as a fraction of u_sp (paper: 1/2).
    pub u_safety_fraction: f64,
    /// Anti-grounding radius r_grounding \[m\].
    pub r_grounding_m: f64,
    /// Speed near hazards u_grounding \[m/s\].
    pub u_grounding_mps: f64,
    /// COLREG roles on.
    pub colregs: bool,
    /// A give-way target acts from this range \[m\] (>= r_safety).
    pub give_way_range_m: f64,
    /// A stand-on target acts only within this range ... \[m\].
    pub stand_on_act_range_m: f64,
    /// ... and only when its predicted CPA is below this \[m\].
    pub min_cpa_m: f64,
    /// Targets are classified within this range \[m\].
    pub colreg_range_m: f64,
    /// Use constant-velocity predictions of the tracks.
    pub predict_targets: bool,
    /// Horizon of those predictions \[s\] (the NMPC's 30 s).
    pub prediction_horizon_s: f64,
    /// Near a hazard, slide along it instead of heading straight away from it.
    pub slide_along_hazards: bool,
}

impl Default for GuidanceParams {
    fn default() -> Self {
        Self {
            eta: 1.0,
            d_safe_m: 2000.0,
            r_safety_m: 400.0,
            gamma_rad: std::f64::consts::FRAC_PI_4,
            u_safety_fraction: 0.5,
            r_grounding_m: 300.0,
            u_grounding_mps: 3.0,
            colregs: true,
            give_way_range_m: 600.0,
            stand_on_act_range_m: 350.0,
            min_cpa_m: 100.0,
            colreg_range_m: 1500.0,
            predict_targets: true,
            prediction_horizon_s: 30.0,
            slide_along_hazards: true,
        }
    }
}

/// A tracked ship: position (N, E) \[m\] and velocity over ground (N, E) \[m/s\].
///
/// Only tracks a consumer may act on reach guidance: the ports pass confirmed and coasting
/// tracks and drop tentative ones.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track {
    /// Track id.
    pub id: u32,
    /// MMSI once AIS has identified the track, else 0.
    pub mmsi: u32,
    /// Position \[m\].
    pub position: [f64; 2],
    /// Velocity \[m/s\].
    pub velocity: [f64; 2],
}

/// The own ship as guidance sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OwnShip {
    /// Position \[m\].
    pub position: [f64; 2],
    /// Velocity over ground \[m/s\].
    pub velocity: [f64; 2],
}

/// Which field is in charge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// LOS only.
    PathFollowing,
    /// A target's field.
    CollisionAvoidance,
    /// The grounding field.
    AntiGrounding,
}

/// One track as guidance classified it in one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EncounterStatus {
    /// Track id.
    pub track_id: u32,
    /// MMSI of the track, 0 when unknown.
    pub mmsi: u32,
    /// The latched situation; `None` while out of `colreg_range_m`, once passed, or with
    /// COLREG roles off.
    pub situation: Option<Situation>,
    /// This track's field acts on the reference now: it is active (not dropped by its role or
    /// by prediction), within its reach, and the mode is collision avoidance.
    pub acting: bool,
    /// Present range \[m\].
    pub range_m: f64,
    /// Predicted closest approach under constant velocities \[m\].
    pub dcpa_m: f64,
    /// Time to that closest approach, negative once past \[s\].
    pub tcpa_s: f64,
}

impl EncounterStatus {
    /// The own ship's role, if there is a situation.
    pub fn role(&self) -> Option<Role> {
        self.situation.map(Situation::role)
    }
}

/// One step's reference.
#[derive(Debug, Clone, PartialEq)]
pub struct GuidanceOutput {
    /// Desired heading \[rad\].
    pub heading_des_rad: f64,
    /// Desired surge \[m/s\].
    pub surge_des_mps: f64,
    /// Normalised field magnitude in \[0, 1\].
    pub weight_mu: f64,
    /// Distance to the closest active obstacle \[m\] (infinite without one).
    pub d_min_m: f64,
    /// Mode in charge.
    pub mode: Mode,
    /// Every track given, in input order, with its classification.
    pub encounters: Vec<EncounterStatus>,
}

/// Repulsive force of one obstacle at `q_i` on a point at `q` (zero beyond `d_safe`).
pub fn repulsive_force(q: [f64; 2], q_i: [f64; 2], eta: f64, d_safe_m: f64) -> [f64; 2] {
    let d = [q[0] - q_i[0], q[1] - q_i[1]];
    let rho = d[0].hypot(d[1]).max(1e-3);
    if rho >= d_safe_m {
        return [0.0; 2];
    }
    let k = eta * (1.0 / rho - 1.0 / d_safe_m) / rho.powi(3);
    [k * d[0], k * d[1]]
}

/// The potential-field guidance with its COLREG latch and the side it rounds a hazard on.
#[derive(Debug, Clone, Default)]
pub struct Guidance {
    params: GuidanceParams,
    colregs: ColregTracker,
    passed: std::collections::BTreeSet<u32>,
    /// Stand-on targets the boat is acting on (rule 17(b)): the LOS course held when the
    /// action began \[rad\] and the heading and speed chosen, once chosen.
    stand_on_acting: std::collections::BTreeMap<u32, (f64, Option<(f64, f64)>)>,
    /// +1 (clockwise) or -1 while sliding round a hazard the path leads into.
    slide_side: Option<f64>,
}

/// A passed target counts as a threat again only when its closest approach is this far ahead
/// \[s\].
const PASSED_HYSTERESIS_S: f64 = 10.0;

/// Time to the closest approach of a pair at relative position `rel` and velocity `v_rel`,
/// negative once it is past (0 for a pair at relative rest) \[s\].
fn signed_tcpa(rel: [f64; 2], v_rel: [f64; 2]) -> f64 {
    let v2 = v_rel[0] * v_rel[0] + v_rel[1] * v_rel[1];
    if v2 > 1e-12 {
        -(rel[0] * v_rel[0] + rel[1] * v_rel[1]) / v2
    } else {
        0.0
    }
}

impl Guidance {
    /// A guidance with `params`.
    pub fn new(params: GuidanceParams) -> Self {
        Self {
            params,
            passed: Default::default(),
            stand_on_acting: Default::default(),
            colregs: ColregTracker::new(
                ClassifierLimits::default(),
                params.colreg_range_m,
                params.r_safety_m,
            ),
            slide_side: None,
        }
    }

    /// The parameters.
    pub fn params(&self) -> &GuidanceParams {
        &self.params
    }

    /// One step at `t_s`: the LOS heading and speed plan, the tracks and the grounding points
    /// (the closest points of nearby hazards, any order) give the reference.
    ///
    /// Every grounding point within `d_safe` repels; the closest decides the anti-grounding
    /// blend. Non-finite tracks or points are ignored.
    pub fn step(
        &mut self,
        t_s: f64,
        own: &OwnShip,
        psi_los_rad: f64,
        u_sp_mps: f64,
        tracks: &[Track],
        grounding_points: &[[f64; 2]],
    ) -> GuidanceOutput {
        let p = self.params;
        let q = own.position;
        let own_k = kinematics(own.position, own.velocity);
        let mut force = [0.0; 2];
        // The closest active track, by blend distance (scaled so a give-way target's longer
        // reach plays the part of r_safety), and its true distance.
        let mut closest_track = f64::INFINITY;
        let mut closest_track_true = f64::INFINITY;
        let mut closest_situation = None;
        let mut encounters = Vec::with_capacity(tracks.len());
        // Blend distance of each encounter's field, infinite when it does not act.
        let mut scaled_of = Vec::with_capacity(tracks.len());
        let finite = |v: [f64; 2]| v[0].is_finite() && v[1].is_finite();
        let tracks = tracks
            .iter()
            .filter(|t| finite(t.position) && finite(t.velocity));
        self.colregs.retain(|id| tracks.clone().any(|t| t.id == id));
        self.passed.retain(|id| tracks.clone().any(|t| t.id == *id));
        self.stand_on_acting
            .retain(|id, _| tracks.clone().any(|t| t.id == *id));
        // The stand-on action of the closest acting track, if it is one: the course held when
        // it began, the relative position and the target's velocity.
        let mut closest_stand_on = None;
        for t in tracks {
            let rel = [t.position[0] - q[0], t.position[1] - q[1]];
            let v_rel = [
                t.velocity[0] - own.velocity[0],
                t.velocity[1] - own.velocity[1],
            ];
            let (tcpa_s, dcpa_m) = cpa(rel, v_rel);
            let range = rel[0].hypot(rel[1]);
            // With predictions, a track acts only if the pair will come within its reach at
            // min(TCPA, horizon) under constant velocities: a target that will pass wide
            // exerts no field and causes no manoeuvre. How hard the boat reacts stays the
            // paper's: it depends on the present range.
            let predicted_range = {
                let tp = tcpa_s.min(p.prediction_horizon_s);
                (rel[0] + v_rel[0] * tp).hypot(rel[1] + v_rel[1] * tp)
            };
            // With predictions on, a target whose closest approach is behind us (opening) is no
            // longer a threat: its field would only push the boat about after the pass. The
            // hysteresis keeps the boat's own manoeuvres from switching it back on and off.
            let was_passed = self.passed.contains(&t.id);
            let passed = p.predict_targets
                && if was_passed {
                    tcpa_s < PASSED_HYSTERESIS_S
                } else {
                    tcpa_s <= 0.0
                };
            if passed {
                self.passed.insert(t.id);
            } else {
                self.passed.remove(&t.id);
            }
            let mut active = !passed;
            let mut reach = p.r_safety_m;
            let mut situation = None;
            let mut stand_on = None;
            if p.colregs {
                let target_k = kinematics(t.position, t.velocity);
                if let Some(e) = self.colregs.update(t_s, t.id, &own_k, &target_k) {
                    situation = Some(e.situation);
                    match e.situation.role() {
                        Role::StandOn => {
                            // Rule 17(b): once it must act, it acts as decisively as a give-way
                            // ship would, and keeps acting until resuming the path is safe.
                            reach = p.give_way_range_m.max(p.r_safety_m);
                            let clearance = STAND_ON_CLEARANCE * p.min_cpa_m;
                            match self.stand_on_acting.get(&t.id).map(|a| a.0) {
                                Some(base)
                                    if range <= reach
                                        && !path_is_clear(
                                            rel,
                                            t.velocity,
                                            psi_los_rad,
                                            u_sp_mps,
                                            clearance,
                                        ) =>
                                {
                                    active = true;
                                    stand_on = Some(base);
                                }
                                Some(_) => {
                                    self.stand_on_acting.remove(&t.id);
                                    active = false;
                                }
                                None => {
                                    active &=
                                        range <= p.stand_on_act_range_m && dcpa_m < p.min_cpa_m;
                                    if active {
                                        self.stand_on_acting.insert(t.id, (psi_los_rad, None));
                                        stand_on = Some(psi_los_rad);
                                    }
                                }
                            }
                        }
                        Role::GiveWay => reach = p.give_way_range_m.max(p.r_safety_m),
                    }
                }
            }
            if p.predict_targets && predicted_range > reach && stand_on.is_none() {
                active = false;
            }
            encounters.push(EncounterStatus {
                track_id: t.id,
                mmsi: t.mmsi,
                situation,
                acting: false,
                range_m: range,
                dcpa_m,
                tcpa_s: signed_tcpa(rel, v_rel),
            });
            // Scale the distance so that `reach` plays the part of r_safety in the blend.
            let scaled = range * p.r_safety_m / reach;
            scaled_of.push(if active { scaled } else { f64::INFINITY });
            if !active {
                continue;
            }
            let f = repulsive_force(q, t.position, p.eta, p.d_safe_m);
            force[0] += f[0];
            force[1] += f[1];
            if scaled < closest_track {
                closest_track = scaled;
                closest_track_true = range;
                closest_situation = situation;
                closest_stand_on = stand_on.map(|base| (t.id, base, rel, t.velocity));
            }
        }
        let mut d_ground = f64::INFINITY;
        for g in grounding_points.iter().filter(|g| finite(**g)) {
            let f = repulsive_force(q, *g, p.eta, p.d_safe_m);
            force[0] += f[0];
            force[1] += f[1];
            d_ground = d_ground.min((q[0] - g[0]).hypot(q[1] - g[1]));
        }
        let magnitude = force[0].hypot(force[1]);
        let alpha = force[1].atan2(force[0]);
        let unit = repulsive_force([p.r_safety_m, 0.0], [0.0; 2], p.eta, p.d_safe_m)[0];
        let weight_mu = if unit > 0.0 {
            (magnitude / unit).min(1.0)
        } else {
            0.0
        };
        let blend = |target: f64, w: f64| wrap_pi(psi_los_rad + w * wrap_pi(target - psi_los_rad));
        let mut slide_side = None;
        let (heading_des_rad, surge_des_mps, d_min_m, mode) =
            if closest_track <= d_ground && closest_track <= p.r_safety_m && magnitude > 0.0 {
                let w = 1.0 - closest_track / p.r_safety_m;
                // Overtaking, slowing down would only keep the boat beside the target longer.
                let u_safety = if closest_situation == Some(Situation::Overtaking) {
                    u_sp_mps
                } else {
                    p.u_safety_fraction * u_sp_mps
                };
                if let Some((id, base, rel, v_target)) = closest_stand_on {
                    // Rule 17(b)/(c): the action that best aids avoiding collision, a turn
                    // to starboard and a speed held in full (see `stand_on_action`). A ship
                    // crossing from port may be let past ahead by slowing down, and must pass
                    // soon, so that the boat does not run beside it at its own speed. From a
                    // ship overtaking from astern the boat keeps its speed: slower, it would
                    // open the range across the target's track more slowly.
                    let (speeds, max_tcpa_s) =
                        if closest_situation == Some(Situation::CrossingStandOn) {
                            (
                                STAND_ON_SPEED_FRACTIONS.map(|f| f * u_sp_mps),
                                STAND_ON_MAX_TCPA_S,
                            )
                        } else {
                            ([u_sp_mps; 4], f64::INFINITY)
                        };
                    let clearance = STAND_ON_CLEARANCE * p.min_cpa_m;
                    // The action chosen is held while it still passes at min_cpa_m: chosen
                    // afresh each step, noise on the track flips it between a slowdown and a
                    // turn.
                    let held = self
                        .stand_on_acting
                        .get(&id)
                        .and_then(|a| a.1)
                        .filter(|&(h, u)| {
                            let (tcpa, dcpa, v_rel) = cpa_on_heading(rel, v_target, h, u);
                            dcpa >= p.min_cpa_m
                                && v_rel >= colreg::MIN_CLOSING_SPEED_MPS
                                && tcpa <= max_tcpa_s
                        });
                    let (heading, u) = held.unwrap_or_else(|| {
                        stand_on_action(base, rel, v_target, &speeds, clearance, max_tcpa_s)
                    });
                    if let Some(a) = self.stand_on_acting.get_mut(&id) {
                        a.1 = Some((heading, u));
                    }
                    (heading, u, closest_track_true, Mode::CollisionAvoidance)
                } else {
                    let mut turn = wrap_pi(alpha - p.gamma_rad - psi_los_rad);
                    if closest_situation.map(Situation::role) == Some(Role::GiveWay)
                        && turn < -std::f64::consts::FRAC_PI_2
                    {
                        // Starboard instead of a large turn to port (see the crate docs).
                        turn += std::f64::consts::TAU;
                    }
                    (
                        wrap_pi(psi_los_rad + w * turn),
                        (1.0 - w) * u_sp_mps + w * u_safety,
                        closest_track_true,
                        Mode::CollisionAvoidance,
                    )
                }
            } else if d_ground < closest_track && d_ground <= p.r_grounding_m && magnitude > 0.0 {
                let w = 1.0 - d_ground / p.r_grounding_m;
                let heading = if p.slide_along_hazards {
                    let (h, side) =
                        slide_heading(alpha, psi_los_rad, p.gamma_rad, w, self.slide_side);
                    slide_side = side;
                    h
                } else {
                    blend(alpha, w)
                };
                (
                    heading,
                    (1.0 - w) * u_sp_mps + w * p.u_grounding_mps.min(u_sp_mps),
                    d_ground,
                    Mode::AntiGrounding,
                )
            } else {
                (
                    wrap_pi(psi_los_rad),
                    u_sp_mps,
                    closest_track_true.min(d_ground),
                    Mode::PathFollowing,
                )
            };
        self.slide_side = slide_side;
        if mode == Mode::CollisionAvoidance {
            for (e, scaled) in encounters.iter_mut().zip(&scaled_of) {
                e.acting = *scaled <= p.r_safety_m;
            }
        }
        GuidanceOutput {
            heading_des_rad,
            surge_des_mps,
            weight_mu,
            d_min_m,
            mode,
            encounters,
        }
    }
}

/// The heading near a hazard whose field points along `alpha`, at blend weight `w`, and the
/// side the boat rounds it on.
///
/// While the path leads away from the hazard (psi_LOS within 90 deg of alpha) this is the
/// paper's blend of psi_LOS towards alpha, and no side is kept. While the path leads into it
/// (a pure repulsive field has a local minimum there, in front of the hazard), the blend goes
/// towards alpha turned by `tilt` to one side (away from the shore and along it at once, as
/// the COLAV tilt gamma slides round a ship), and that side is latched (`side`, +1 clockwise)
/// until the path leads away again or the hazard is out of reach: the side nearer psi_LOS is
/// chosen once, on entry. Without the latch the boat stalls beside an islet: there psi_LOS
/// points back across the islet to the path, nearly opposite alpha, and the nearer side flips
/// from step to step. The blend is taken in the latched sense, from psi_LOS round to the
/// target without wrapping, so that a psi_LOS beyond the opposite of alpha does not turn the
/// boat back; at weight w the heading is alpha + side ((1 - w) phi + w tilt), phi the angle
/// of psi_LOS from alpha measured in that sense (in (90, 270) deg). The boat moves along the
/// shore where that angle is 90 deg: for psi_LOS straight into the hazard and tilt 45 deg,
/// at w = 2/3 (a third of r_grounding off).
pub fn slide_heading(
    alpha_rad: f64,
    psi_los_rad: f64,
    tilt_rad: f64,
    w: f64,
    side: Option<f64>,
) -> (f64, Option<f64>) {
    let phi = wrap_pi(psi_los_rad - alpha_rad);
    if phi.abs() <= std::f64::consts::FRAC_PI_2 {
        return (wrap_pi(psi_los_rad - w * phi), None);
    }
    let side = side.unwrap_or(if phi >= 0.0 { 1.0 } else { -1.0 });
    let phi_side = (side * phi).rem_euclid(std::f64::consts::TAU);
    let rel = (1.0 - w) * phi_side + w * tilt_rad;
    (wrap_pi(alpha_rad + side * rel), Some(side))
}

/// The stand-on ship acts for a clearance of this many `min_cpa_m` (150 m by default, between
/// the literature's minimum CPA of 100 m and its preferred 190 m for small craft).
const STAND_ON_CLEARANCE: f64 = 1.5;

/// Starboard turns the stand-on action considers, from the course held, in steps of 5 deg up
/// to 180 deg.
const STAND_ON_TURN_STEP_DEG: f64 = 5.0;

/// Speeds the stand-on action considers for a ship crossing from port, as fractions of the
/// speed plan.
const STAND_ON_SPEED_FRACTIONS: [f64; 4] = [1.0, 0.75, 0.5, 0.25];

/// A ship crossing from port must be past within this \[s\]: a course beside it at its own
/// speed keeps the range but never lets it pass.
const STAND_ON_MAX_TCPA_S: f64 = 60.0;

/// Predicted closest approach of a target at relative position `rel` with velocity `v_target`
/// to the own ship sailing `heading` at `speed`: the time to it (0 once the pair is opening)
/// \[s\], the distance (the present range once opening) \[m\] and the relative speed \[m/s\].
fn cpa_on_heading(rel: [f64; 2], v_target: [f64; 2], heading: f64, speed: f64) -> (f64, f64, f64) {
    let v_rel = [
        v_target[0] - speed * heading.cos(),
        v_target[1] - speed * heading.sin(),
    ];
    let (tcpa, dcpa) = cpa(rel, v_rel);
    (tcpa, dcpa, v_rel[0].hypot(v_rel[1]))
}

/// Whether resuming the path (`psi_los` at `speed`) passes the target at `clearance` or more,
/// or opens the range: then a stand-on action is over.
fn path_is_clear(
    rel: [f64; 2],
    v_target: [f64; 2],
    psi_los: f64,
    speed: f64,
    clearance: f64,
) -> bool {
    let (tcpa, dcpa, _) = cpa_on_heading(rel, v_target, psi_los, speed);
    tcpa <= 0.0 || dcpa >= clearance
}

/// The heading and speed of a stand-on ship that must act (rule 17(b)): of the turns to
/// starboard from the course held, `base`, and the `speeds` given (the first the speed plan),
/// the cheapest that passes the target (at relative position `rel`, velocity `v_target`) at
/// `clearance` within `max_tcpa_s` under constant velocities, else the one that passes it
/// widest. A turn of 90 deg costs as much as stopping. Always to starboard (rule 17(c): for a
/// ship crossing from port, not a turn to port towards it), and not blended with the LOS
/// heading: off the path the LOS points back across it, towards the target, and the paper's
/// field, tilted by gamma, points across the target's course, so that the boat ends up
/// running beside it (the stand-on scenarios passed at 55 to 65 m). The caller holds the
/// action while it still passes at `min_cpa_m` and chooses afresh, from where the boat's lag
/// has left it, when it does not.
pub fn stand_on_action(
    base: f64,
    rel: [f64; 2],
    v_target: [f64; 2],
    speeds: &[f64],
    clearance: f64,
    max_tcpa_s: f64,
) -> (f64, f64) {
    let u_max = speeds.iter().copied().fold(0.0, f64::max).max(1e-9);
    let steps = (180.0 / STAND_ON_TURN_STEP_DEG) as usize;
    let mut widest = (f64::NEG_INFINITY, base, u_max);
    let mut cheapest: Option<(f64, f64, f64)> = None;
    for k in 0..=steps {
        let turn = (k as f64 * STAND_ON_TURN_STEP_DEG).to_radians();
        let heading = wrap_pi(base + turn);
        for &u in speeds {
            let (tcpa, dcpa, v_rel) = cpa_on_heading(rel, v_target, heading, u);
            if dcpa > widest.0 + 1e-9 {
                widest = (dcpa, heading, u);
            }
            // A pair at relative rest keeps its range but never passes.
            let passes = v_rel >= colreg::MIN_CLOSING_SPEED_MPS && tcpa <= max_tcpa_s;
            let cost = turn / std::f64::consts::FRAC_PI_2 + (1.0 - u / u_max);
            if dcpa >= clearance && passes && cheapest.is_none_or(|c| cost < c.0 - 1e-9) {
                cheapest = Some((cost, heading, u));
            }
        }
    }
    match cheapest {
        Some((_, heading, u)) => (heading, u),
        None => (widest.1, widest.2),
    }
}

fn kinematics(position: [f64; 2], velocity: [f64; 2]) -> Kinematics {
    Kinematics {
        position,
        course_rad: velocity[1].atan2(velocity[0]),
        speed_mps: velocity[0].hypot(velocity[1]),
    }
}

#[cfg(test)]
mod tests;
