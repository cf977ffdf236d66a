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
//! The steps of [`Guidance::step`]: classify and predict every track (`assess`), plan the
//! COLREG manoeuvre (`plan`), sum the fields (`field`), choose the mode (`choose_mode`), shape
//! the reference (`shape`) and bound its rates ([`manoeuvre::RateLimiter`]).
//!
//! Beyond the paper, each with an off switch ([`GuidanceParams::colregs`],
//! [`GuidanceParams::colreg_manoeuvres`], [`GuidanceParams::predict_targets`]):
//! - Planned give-way manoeuvres ([`manoeuvre`], DECISIONS.md "Guidance: planned COLREG
//!   manoeuvres around the paper's fields"): a ship the boat gives way to gets a readily
//!   apparent starboard action early, from its predicted CPA and TCPA on the path, held until
//!   passed and clear; overtaking runs at a lateral offset. The fields blend around that
//!   course as the paper's blend around LOS; the give-way target's own field then acts only
//!   in close quarters. The paragraph on give-way targets below is the behaviour without it.
//! - The reference moves at bounded rates (`heading_rate_max_radps`, `surge_rate_max_mps2`),
//!   so that mode changes blend.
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
pub mod manoeuvre;
pub mod ports;

use colreg::{ClassifierLimits, ColregTracker, Kinematics, Role, Situation};
use fairway_model::geometry::{cpa, wrap_pi};
use fairway_scenario::GuidanceConfig;
use manoeuvre::{
    offset_from_target, overtake_heading, plan_give_way, Constraint, GiveWayPlan, Hazards,
    Manoeuvre, RateLimiter,
};
use serde::{Deserialize, Serialize};

/// Guidance parameters (from the scenario's `[guidance]`, [`GuidanceParams::from_config`]; the
/// defaults and the meaning of each are the config's).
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
    /// Roles stay latched until the pair has passed and opened beyond this \[m\].
    pub role_release_m: f64,
    /// Planned COLREG manoeuvres for the ships the boat gives way to ([`manoeuvre`]).
    pub colreg_manoeuvres: bool,
    /// CPA a give-way action aims for, and the overtaking offset \[m\].
    pub pass_cpa_m: f64,
    /// A give-way action begins at this predicted TCPA on the path \[s\].
    pub give_way_tcpa_s: f64,
    /// Smallest course change of a give-way action \[rad\].
    pub min_turn_rad: f64,
    /// Overtaking, return once this far ahead of the target \[m\].
    pub overtake_clear_ahead_m: f64,
    /// Largest rate of the heading reference \[rad/s\].
    pub heading_rate_max_radps: f64,
    /// Largest rate of the surge reference \[m/s^2\].
    pub surge_rate_max_mps2: f64,
    /// At the goal, the speed to move off from a target at \[m/s\].
    pub loiter_speed_mps: f64,
}

impl GuidanceParams {
    /// The parameters of a scenario's `[guidance]`. The defaults are the config's
    /// ([`GuidanceConfig::default`]), written once.
    pub fn from_config(c: &GuidanceConfig) -> Self {
        Self {
            eta: c.eta,
            d_safe_m: c.d_safe_m,
            r_safety_m: c.r_safety_m,
            gamma_rad: c.gamma_deg.to_radians(),
            u_safety_fraction: c.u_safety_fraction,
            r_grounding_m: c.r_grounding_m,
            u_grounding_mps: c.u_grounding_mps,
            colregs: c.colregs,
            give_way_range_m: c.give_way_range_m,
            stand_on_act_range_m: c.stand_on_act_range_m,
            min_cpa_m: c.min_cpa_m,
            colreg_range_m: c.colreg_range_m,
            predict_targets: c.predict_targets,
            prediction_horizon_s: c.prediction_horizon_s,
            slide_along_hazards: c.slide_along_hazards,
            role_release_m: c.role_release_m,
            colreg_manoeuvres: c.colreg_manoeuvres,
            pass_cpa_m: c.pass_cpa_m,
            give_way_tcpa_s: c.give_way_tcpa_s,
            min_turn_rad: c.min_turn_deg.to_radians(),
            overtake_clear_ahead_m: c.overtake_clear_ahead_m,
            heading_rate_max_radps: c.heading_rate_max_dps.to_radians(),
            surge_rate_max_mps2: c.surge_rate_max_mps2,
            loiter_speed_mps: c.loiter_speed_mps,
        }
    }
}

impl Default for GuidanceParams {
    fn default() -> Self {
        Self::from_config(&GuidanceConfig::default())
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

/// What guidance keeps between steps about one track (forgotten once it is no longer
/// tracked). The COLREG situation itself is latched in [`ColregTracker`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct TrackMemory {
    /// Its closest approach is behind the pair (with [`PASSED_HYSTERESIS_S`]).
    passed: bool,
    /// When its present encounter was latched \[s\]; `None` without one.
    encounter_since_s: Option<f64>,
    /// The LOS course when the role was assigned: the course a stand-on ship holds \[rad\].
    role_course_rad: f64,
    /// The course held for a ship crossing from port while it would pass close, once held
    /// \[rad\].
    hold_course_rad: Option<f64>,
    /// The stand-on action for it, from the moment it began (rule 17(b)).
    stand_on: Option<StandOnAction>,
    /// How far the give-way action for it has got.
    give_way: GiveWayStage,
    /// Overtaking it: +1 on its starboard side, -1 on its port side, once chosen.
    overtake_side: Option<f64>,
}

/// The give-way action for one encounter.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
enum GiveWayStage {
    /// Not (yet) needed: it passes clear on the path, or is not close enough in time.
    #[default]
    Idle,
    /// The boat is acting for it.
    Acting,
    /// Passed and clear: no more action for this encounter.
    Cleared,
}

/// The give-way manoeuvre under way, for every ship it is for.
#[derive(Debug, Clone, Copy, PartialEq)]
struct GiveWayManoeuvre {
    /// The course held when it began \[rad\].
    course_held_rad: f64,
    /// The heading and speed chosen and the starboard turn they make, once chosen.
    chosen: Option<(Manoeuvre, f64)>,
}

/// A stand-on action under way.
#[derive(Debug, Clone, Copy, PartialEq)]
struct StandOnAction {
    /// The course held when the action began \[rad\].
    course_held_rad: f64,
    /// The heading and speed chosen, once chosen (held while they still pass clear).
    chosen: Option<Manoeuvre>,
}

/// The potential-field guidance with its COLREG latch and the side it rounds a hazard on.
#[derive(Debug, Clone, Default)]
pub struct Guidance {
    params: GuidanceParams,
    colregs: ColregTracker,
    /// Per track id.
    memory: std::collections::BTreeMap<u32, TrackMemory>,
    /// +1 (clockwise) or -1 while sliding round a hazard the path leads into.
    slide_side: Option<f64>,
    /// The give-way manoeuvre under way.
    manoeuvre: Option<GiveWayManoeuvre>,
    /// The rates of the reference.
    limiter: RateLimiter,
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

/// The inputs of one step that every sub-step reads.
#[derive(Debug, Clone, Copy)]
struct StepInput<'a> {
    t_s: f64,
    own: &'a OwnShip,
    psi_los_rad: f64,
    u_sp_mps: f64,
}

/// One track's constant-velocity prediction relative to the own ship.
#[derive(Debug, Clone, Copy)]
struct Prediction {
    /// Target minus own position \[m\].
    rel: [f64; 2],
    /// Target minus own velocity \[m/s\].
    v_rel: [f64; 2],
    /// Present range \[m\].
    range_m: f64,
    /// Time to the closest approach, 0 once past \[s\].
    tcpa_s: f64,
    /// Distance at the closest approach \[m\].
    dcpa_m: f64,
}

impl Prediction {
    fn of(own: &OwnShip, t: &Track) -> Self {
        let rel = [
            t.position[0] - own.position[0],
            t.position[1] - own.position[1],
        ];
        let v_rel = [
            t.velocity[0] - own.velocity[0],
            t.velocity[1] - own.velocity[1],
        ];
        let (tcpa_s, dcpa_m) = cpa(rel, v_rel);
        Self {
            rel,
            v_rel,
            range_m: rel[0].hypot(rel[1]),
            tcpa_s,
            dcpa_m,
        }
    }

    /// The range at min(TCPA, `horizon_s`) \[m\].
    fn range_within(&self, horizon_s: f64) -> f64 {
        let tp = self.tcpa_s.min(horizon_s);
        (self.rel[0] + self.v_rel[0] * tp).hypot(self.rel[1] + self.v_rel[1] * tp)
    }
}

/// One track after classification and prediction: whether and how its field acts.
#[derive(Debug, Clone, Copy)]
struct Assessed {
    track: Track,
    prediction: Prediction,
    situation: Option<Situation>,
    /// Its field acts (not dropped by its role or by prediction).
    active: bool,
    /// The distance at which it takes the part of r_safety in the blend \[m\].
    reach_m: f64,
    /// The course held by the stand-on action for it, if one is under way \[rad\].
    stand_on_course_rad: Option<f64>,
    /// The own ship gives way to it with a planned manoeuvre (its field acts only in close
    /// quarters).
    give_way: bool,
    /// The give-way manoeuvre under way is for it.
    in_manoeuvre: bool,
}

impl Assessed {
    /// The range scaled so that `reach_m` plays the part of r_safety; infinite when the
    /// field does not act.
    fn blend_distance_m(&self, r_safety_m: f64) -> f64 {
        if self.active {
            self.prediction.range_m * r_safety_m / self.reach_m
        } else {
            f64::INFINITY
        }
    }
}

/// The sum of the fields and what is closest.
#[derive(Debug, Clone, Copy)]
struct Field {
    force: [f64; 2],
    /// Index (into the assessed tracks) of the closest acting track by blend distance.
    closest: Option<usize>,
    /// Its blend distance \[m\] (infinite without one).
    closest_blend_m: f64,
    /// The closest grounding point's distance \[m\] (infinite without one).
    ground_m: f64,
}

impl Field {
    fn magnitude(&self) -> f64 {
        self.force[0].hypot(self.force[1])
    }

    /// The field's direction alpha \[rad\].
    fn alpha(&self) -> f64 {
        self.force[1].atan2(self.force[0])
    }
}

fn finite(v: [f64; 2]) -> bool {
    v[0].is_finite() && v[1].is_finite()
}

impl Guidance {
    /// A guidance with `params`.
    pub fn new(params: GuidanceParams) -> Self {
        Self {
            params,
            memory: Default::default(),
            colregs: ColregTracker::new(
                ClassifierLimits::default(),
                params.colreg_range_m,
                params.role_release_m,
            ),
            slide_side: None,
            manoeuvre: None,
            limiter: RateLimiter::default(),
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
    /// blend. Non-finite tracks or points are ignored. The steps, in order: classify and
    /// predict every track (`assess`), plan the COLREG manoeuvre (`plan`), sum the fields
    /// (`field`), choose the mode (`choose_mode`), shape the reference (`shape`) and bound its
    /// rates.
    pub fn step(
        &mut self,
        t_s: f64,
        own: &OwnShip,
        psi_los_rad: f64,
        u_sp_mps: f64,
        tracks: &[Track],
        grounding_points: &[[f64; 2]],
    ) -> GuidanceOutput {
        let input = StepInput {
            t_s,
            own,
            psi_los_rad,
            u_sp_mps,
        };
        let tracks: Vec<Track> = tracks
            .iter()
            .filter(|t| finite(t.position) && finite(t.velocity))
            .copied()
            .collect();
        self.colregs.retain(|id| tracks.iter().any(|t| t.id == id));
        self.memory
            .retain(|id, _| tracks.iter().any(|t| t.id == *id));
        let mut assessed: Vec<Assessed> = tracks.iter().map(|t| self.assess(&input, t)).collect();
        let planned = self.plan(&input, &mut assessed, grounding_points);
        let held = match planned {
            Some(_) => None,
            None => self.stand_on_course(&input, &assessed),
        };
        // The fields blend around the planned manoeuvre (or the course a stand-on ship holds)
        // as the paper's blend around LOS.
        let nominal = planned.or(held).map_or(input, |m| StepInput {
            psi_los_rad: m.heading_rad,
            u_sp_mps: m.surge_mps,
            ..input
        });
        let field = self.field(own.position, &assessed, grounding_points);
        let field_mode = self.choose_mode(&field);
        let (heading, surge, mut d_min_m) = self.shape(&nominal, field_mode, &field, &assessed);
        let mode = match (field_mode, planned) {
            (Mode::PathFollowing, Some(_)) => {
                d_min_m = assessed
                    .iter()
                    .filter(|a| a.in_manoeuvre)
                    .map(|a| a.prediction.range_m)
                    .fold(field.ground_m, f64::min);
                Mode::CollisionAvoidance
            }
            (m, _) => m,
        };
        let p = self.params;
        let (heading_des_rad, surge_des_mps) = self.limiter.limit(
            t_s,
            heading,
            surge,
            p.heading_rate_max_radps,
            p.surge_rate_max_mps2,
        );
        let r_safety = p.r_safety_m;
        let encounters = assessed
            .iter()
            .map(|a| EncounterStatus {
                track_id: a.track.id,
                mmsi: a.track.mmsi,
                situation: a.situation,
                acting: a.in_manoeuvre
                    || (field_mode == Mode::CollisionAvoidance
                        && a.blend_distance_m(r_safety) <= r_safety),
                range_m: a.prediction.range_m,
                dcpa_m: a.prediction.dcpa_m,
                tcpa_s: signed_tcpa(a.prediction.rel, a.prediction.v_rel),
            })
            .collect();
        GuidanceOutput {
            heading_des_rad,
            surge_des_mps,
            weight_mu: self.weight_mu(&field),
            d_min_m,
            mode,
            encounters,
        }
    }

    /// Classifies and predicts one track: its latched situation, whether it has passed, and
    /// whether its field acts and from which reach.
    ///
    /// With predictions, a track acts only if the pair will come within its reach at
    /// min(TCPA, horizon) under constant velocities: a target that will pass wide exerts no
    /// field and causes no manoeuvre. How hard the boat reacts stays the paper's: it depends
    /// on the present range.
    fn assess(&mut self, input: &StepInput, t: &Track) -> Assessed {
        let p = self.params;
        let prediction = Prediction::of(input.own, t);
        let passed = self.update_passed(t.id, &prediction);
        let mut a = Assessed {
            track: *t,
            prediction,
            situation: None,
            active: !passed,
            reach_m: p.r_safety_m,
            stand_on_course_rad: None,
            give_way: false,
            in_manoeuvre: false,
        };
        if p.colregs {
            let own_k = kinematics(input.own.position, input.own.velocity);
            let target_k = kinematics(t.position, t.velocity);
            let encounter = self.colregs.update(input.t_s, t.id, &own_k, &target_k);
            let memory = self.memory.entry(t.id).or_default();
            if memory.encounter_since_s != encounter.map(|e| e.since_s) {
                // A new encounter (or none): its role, the course when it was assigned, and
                // nothing done for it yet.
                *memory = TrackMemory {
                    passed: memory.passed,
                    encounter_since_s: encounter.map(|e| e.since_s),
                    role_course_rad: input.psi_los_rad,
                    ..Default::default()
                };
            }
            if let Some(e) = encounter {
                a.situation = Some(e.situation);
                a.reach_m = p.give_way_range_m.max(p.r_safety_m);
                match e.situation.role() {
                    Role::StandOn => self.stand_on_latch(input, &mut a),
                    Role::GiveWay if self.plans_manoeuvres() => {
                        // The planned action gives way; the field only in close quarters.
                        a.give_way = true;
                        a.reach_m = p.r_safety_m;
                        a.active &= prediction.dcpa_m < p.min_cpa_m;
                    }
                    Role::GiveWay => {}
                }
            }
        }
        if p.predict_targets
            && prediction.range_within(p.prediction_horizon_s) > a.reach_m
            && a.stand_on_course_rad.is_none()
        {
            a.active = false;
        }
        a
    }

    /// With predictions on, a target whose closest approach is behind us (opening) is no
    /// longer a threat: its field would only push the boat about after the pass. The
    /// hysteresis keeps the boat's own manoeuvres from switching it back on and off.
    fn update_passed(&mut self, id: u32, prediction: &Prediction) -> bool {
        let predict = self.params.predict_targets;
        let memory = self.memory.entry(id).or_default();
        memory.passed = predict
            && if memory.passed {
                prediction.tcpa_s < PASSED_HYSTERESIS_S
            } else {
                prediction.tcpa_s <= 0.0
            };
        memory.passed
    }

    /// Whether give-way actions are planned ([`manoeuvre`]): with COLREG roles, predictions
    /// and `colreg_manoeuvres` on.
    fn plans_manoeuvres(&self) -> bool {
        let p = self.params;
        p.colregs && p.predict_targets && p.colreg_manoeuvres
    }

    /// The speed plan, or at the goal (a plan of 0) the speed to move off at \[m/s\].
    fn speed_plan(&self, input: &StepInput) -> f64 {
        if input.u_sp_mps > 0.0 {
            input.u_sp_mps
        } else {
            self.params.loiter_speed_mps
        }
    }

    /// The give-way manoeuvre, if one is needed (see [`manoeuvre`]), and which ships it is
    /// for (their `in_manoeuvre`).
    ///
    /// An encounter the boat gives way to needs action once, on the path (LOS course and
    /// speed plan), its predicted CPA is below `pass_cpa_m` at a TCPA of at most
    /// `give_way_tcpa_s`: a ship that passes clear gets none. The action lasts until the pair
    /// has passed and resuming the path passes it at `pass_cpa_m` (or opens the range), or,
    /// overtaking, until the boat is `overtake_clear_ahead_m` ahead of it; then the encounter
    /// is done, and the boat returns to its path at the reference's rates. Overtaking alone,
    /// the boat runs on a line parallel to the target's course at `pass_cpa_m` on its
    /// starboard side (its port side when already well over there); otherwise it turns to
    /// starboard ([`plan_give_way`]), holding the plan while it still passes every ship it
    /// is for at [`HOLD_FRACTION`] of the clearance and every other ship at `min_cpa_m`.
    fn plan(
        &mut self,
        input: &StepInput,
        assessed: &mut [Assessed],
        grounding_points: &[[f64; 2]],
    ) -> Option<Manoeuvre> {
        if !self.plans_manoeuvres() {
            return None;
        }
        let p = self.params;
        let path = Manoeuvre {
            heading_rad: input.psi_los_rad,
            surge_mps: input.u_sp_mps,
        };
        let (mut threats, mut others) = (Vec::new(), Vec::new());
        for (i, a) in assessed.iter().enumerate() {
            let c = Constraint {
                rel: a.prediction.rel,
                velocity: a.track.velocity,
                clearance_m: p.pass_cpa_m,
            };
            let Some(situation) = a.situation else {
                continue;
            };
            let memory = self.memory.entry(a.track.id).or_default();
            let other = Constraint {
                clearance_m: p.min_cpa_m,
                ..c
            };
            if !a.give_way {
                if !memory.passed {
                    others.push(other);
                }
                continue;
            }
            let overtaking = situation == Situation::Overtaking;
            match memory.give_way {
                GiveWayStage::Cleared => continue,
                GiveWayStage::Acting => {
                    let done = if overtaking {
                        offset_from_target(c.rel, c.velocity).0 >= p.overtake_clear_ahead_m
                    } else {
                        signed_tcpa(a.prediction.rel, a.prediction.v_rel) <= 0.0
                            && c.cleared_by(&path, 1.0)
                    };
                    if done {
                        memory.give_way = GiveWayStage::Cleared;
                        continue;
                    }
                }
                GiveWayStage::Idle => {
                    let (tcpa, dcpa) = c.cpa_under(&path);
                    if !(tcpa > 0.0 && tcpa <= p.give_way_tcpa_s && dcpa < p.pass_cpa_m) {
                        others.push(other);
                        continue;
                    }
                    memory.give_way = GiveWayStage::Acting;
                }
            }
            threats.push((i, c, overtaking));
        }
        if threats.is_empty() {
            self.manoeuvre = None;
            return None;
        }
        for (i, _, _) in &threats {
            assessed[*i].in_manoeuvre = true;
        }
        let u_plan = self.speed_plan(input);
        // The course held: LOS, or the present course where that is further to starboard
        // (off the path LOS points back across it): the action turns to starboard of both.
        let course_held_rad = starboard_most(input.psi_los_rad, course_of(input.own.velocity));
        let state = self.manoeuvre.get_or_insert(GiveWayManoeuvre {
            course_held_rad,
            chosen: None,
        });
        if threats.iter().all(|t| t.2) {
            let (i, c, _) = threats
                .iter()
                .min_by(|a, b| {
                    assessed[a.0]
                        .prediction
                        .range_m
                        .total_cmp(&assessed[b.0].prediction.range_m)
                })
                .copied()?;
            let memory = self.memory.entry(assessed[i].track.id).or_default();
            let side = *memory.overtake_side.get_or_insert_with(|| {
                let (_, across) = offset_from_target(c.rel, c.velocity);
                if across < -0.5 * p.pass_cpa_m {
                    -1.0
                } else {
                    1.0
                }
            });
            return Some(Manoeuvre {
                heading_rad: overtake_heading(
                    c.rel,
                    c.velocity,
                    side,
                    p.pass_cpa_m,
                    OVERTAKE_LOOKAHEAD_M,
                ),
                surge_mps: u_plan,
            });
        }
        let give_way: Vec<Constraint> = threats.iter().map(|t| t.1).collect();
        let held = state.chosen.filter(|(m, _)| {
            give_way.iter().all(|c| c.cleared_by(m, HOLD_FRACTION))
                && others.iter().all(|c| c.cleared_by(m, 1.0))
        });
        let (m, turn) = held.unwrap_or_else(|| {
            plan_give_way(&GiveWayPlan {
                course_held_rad: state.course_held_rad,
                speed_mps: u_plan,
                min_turn_rad: p.min_turn_rad,
                turned_rad: state.chosen.map_or(0.0, |c| c.1),
                give_way: &give_way,
                others: &others,
                hazards: Hazards {
                    own_position: input.own.position,
                    points: grounding_points,
                    look_ahead_s: HAZARD_LOOK_AHEAD_S,
                    margin_m: p.r_grounding_m / 3.0,
                },
            })
        });
        state.chosen = Some((m, turn));
        Some(m)
    }

    /// Rule 17(a): while a ship crossing from port would pass closer than `pass_cpa_m` on the
    /// course held since its role was assigned, the boat keeps that course (and its speed
    /// plan) instead of following LOS, which may turn it towards the ship (back to the path
    /// after an earlier action, say). `None` when no such ship is met, or one is acted on.
    fn stand_on_course(&mut self, input: &StepInput, assessed: &[Assessed]) -> Option<Manoeuvre> {
        if !self.plans_manoeuvres() || input.u_sp_mps <= 0.0 {
            return None;
        }
        let p = self.params;
        let own_course = course_of(input.own.velocity);
        assessed
            .iter()
            .filter(|a| a.situation == Some(Situation::CrossingStandOn) && !a.active)
            .filter_map(|a| {
                let memory = self.memory.get_mut(&a.track.id)?;
                let course = memory
                    .hold_course_rad
                    .unwrap_or_else(|| starboard_most(memory.role_course_rad, own_course));
                let hold = Manoeuvre {
                    heading_rad: course,
                    surge_mps: input.u_sp_mps,
                };
                let c = Constraint {
                    rel: a.prediction.rel,
                    velocity: a.track.velocity,
                    clearance_m: p.pass_cpa_m,
                };
                let (tcpa, dcpa) = c.cpa_under(&hold);
                let risk = !memory.passed && tcpa > 0.0 && dcpa < p.pass_cpa_m;
                memory.hold_course_rad = risk.then_some(course);
                risk.then_some((tcpa, hold))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, hold)| hold)
    }

    /// Rule 17: a stand-on target exerts no field until it must be acted on (within
    /// `stand_on_act_range_m` on a predicted CPA below `min_cpa_m`); then the boat acts as
    /// decisively as a give-way ship would, and keeps acting until resuming the path is safe.
    fn stand_on_latch(&mut self, input: &StepInput, a: &mut Assessed) {
        let p = self.params;
        let clearance = STAND_ON_CLEARANCE * p.min_cpa_m;
        let memory = self.memory.entry(a.track.id).or_default();
        let pr = &a.prediction;
        match memory.stand_on.map(|s| s.course_held_rad) {
            Some(held)
                if pr.range_m <= a.reach_m
                    && !path_is_clear(
                        pr.rel,
                        a.track.velocity,
                        input.psi_los_rad,
                        input.u_sp_mps,
                        clearance,
                    ) =>
            {
                a.active = true;
                a.stand_on_course_rad = Some(held);
            }
            Some(_) => {
                memory.stand_on = None;
                a.active = false;
            }
            None => {
                a.active &= pr.range_m <= p.stand_on_act_range_m && pr.dcpa_m < p.min_cpa_m;
                if a.active {
                    // Rule 17: the course held is the one when the role was assigned, not
                    // the LOS course of the moment (off the path it points back across it),
                    // or the present course where that is further to starboard: the action
                    // never turns to port (rule 17(c)).
                    let held = memory.hold_course_rad.unwrap_or_else(|| {
                        starboard_most(memory.role_course_rad, course_of(input.own.velocity))
                    });
                    memory.stand_on = Some(StandOnAction {
                        course_held_rad: held,
                        chosen: None,
                    });
                    a.stand_on_course_rad = Some(held);
                }
            }
        }
    }

    /// Sums the fields of the acting tracks and of every grounding point, and finds the
    /// closest of each.
    fn field(&self, q: [f64; 2], assessed: &[Assessed], grounding_points: &[[f64; 2]]) -> Field {
        let p = self.params;
        let mut f = Field {
            force: [0.0; 2],
            closest: None,
            closest_blend_m: f64::INFINITY,
            ground_m: f64::INFINITY,
        };
        for (i, a) in assessed.iter().enumerate().filter(|(_, a)| a.active) {
            let fi = repulsive_force(q, a.track.position, p.eta, p.d_safe_m);
            f.force[0] += fi[0];
            f.force[1] += fi[1];
            let blend = a.blend_distance_m(p.r_safety_m);
            if blend < f.closest_blend_m {
                f.closest_blend_m = blend;
                f.closest = Some(i);
            }
        }
        for g in grounding_points.iter().filter(|g| finite(**g)) {
            let fi = repulsive_force(q, *g, p.eta, p.d_safe_m);
            f.force[0] += fi[0];
            f.force[1] += fi[1];
            f.ground_m = f.ground_m.min((q[0] - g[0]).hypot(q[1] - g[1]));
        }
        f
    }

    /// `weight_mu` = |F| normalised by the field of one obstacle at `r_safety`, in \[0, 1\].
    fn weight_mu(&self, field: &Field) -> f64 {
        let p = self.params;
        let unit = repulsive_force([p.r_safety_m, 0.0], [0.0; 2], p.eta, p.d_safe_m)[0];
        if unit > 0.0 {
            (field.magnitude() / unit).min(1.0)
        } else {
            0.0
        }
    }

    /// The closest of them decides: a track within `r_safety` (by blend distance) and no
    /// nearer than the closest hazard, else a hazard within `r_grounding`, else the path.
    fn choose_mode(&self, field: &Field) -> Mode {
        let p = self.params;
        let pushed = field.magnitude() > 0.0;
        if field.closest_blend_m <= field.ground_m
            && field.closest_blend_m <= p.r_safety_m
            && pushed
        {
            Mode::CollisionAvoidance
        } else if field.ground_m < field.closest_blend_m
            && field.ground_m <= p.r_grounding_m
            && pushed
        {
            Mode::AntiGrounding
        } else {
            Mode::PathFollowing
        }
    }

    /// The heading and speed of `mode` and the distance to what decided it.
    fn shape(
        &mut self,
        input: &StepInput,
        mode: Mode,
        field: &Field,
        assessed: &[Assessed],
    ) -> (f64, f64, f64) {
        let closest = field.closest.map(|i| &assessed[i]);
        let closest_range = closest.map_or(f64::INFINITY, |a| a.prediction.range_m);
        let mut slide_side = None;
        let out = match (mode, closest) {
            (Mode::CollisionAvoidance, Some(a)) => {
                let (h, u) = match a.stand_on_course_rad {
                    Some(held) => self.stand_on_reference(input, a, held),
                    None => self.avoidance_reference(input, field, a),
                };
                (h, u, closest_range)
            }
            (Mode::AntiGrounding, _) => {
                let (h, u, side) = self.grounding_reference(input, field);
                slide_side = side;
                (h, u, field.ground_m)
            }
            _ => (
                wrap_pi(input.psi_los_rad),
                input.u_sp_mps,
                closest_range.min(field.ground_m),
            ),
        };
        self.slide_side = slide_side;
        out
    }

    /// The paper's blend towards the field tilted by gamma, turned the long way round to
    /// starboard instead of far to port for a ship the boat gives way to (see the crate docs).
    /// Overtaking, the boat keeps its speed plan: slowing down would only keep it beside the
    /// target longer.
    fn avoidance_reference(&self, input: &StepInput, field: &Field, a: &Assessed) -> (f64, f64) {
        let p = self.params;
        let w = 1.0 - field.closest_blend_m / p.r_safety_m;
        let u_safety = if input.u_sp_mps <= 0.0 {
            // At the goal: move off along the field instead of waiting to be run into.
            p.loiter_speed_mps
        } else if a.situation == Some(Situation::Overtaking) {
            input.u_sp_mps
        } else {
            p.u_safety_fraction * input.u_sp_mps
        };
        let mut turn = wrap_pi(field.alpha() - p.gamma_rad - input.psi_los_rad);
        if a.situation.map(Situation::role) == Some(Role::GiveWay)
            && turn < -std::f64::consts::FRAC_PI_2
        {
            turn += std::f64::consts::TAU;
        }
        (
            wrap_pi(input.psi_los_rad + w * turn),
            (1.0 - w) * input.u_sp_mps + w * u_safety,
        )
    }

    /// Rule 17(b)/(c): the action that best aids avoiding collision, a turn to starboard and a
    /// speed held in full (see [`stand_on_action`]). A ship crossing from port may be let past
    /// ahead by slowing down, and must pass soon, so that the boat does not run beside it at
    /// its own speed. From a ship overtaking from astern the boat keeps its speed: slower, it
    /// would open the range across the target's track more slowly. The action chosen is held
    /// while it still passes at `min_cpa_m`: chosen afresh each step, noise on the track flips
    /// it between a slowdown and a turn.
    fn stand_on_reference(&mut self, input: &StepInput, a: &Assessed, held: f64) -> (f64, f64) {
        let p = self.params;
        let u_sp = self.speed_plan(input);
        let (speeds, max_tcpa_s) = if a.situation == Some(Situation::CrossingStandOn) {
            (
                STAND_ON_SPEED_FRACTIONS.map(|f| f * u_sp),
                STAND_ON_MAX_TCPA_S,
            )
        } else {
            ([u_sp; 4], f64::INFINITY)
        };
        let clearance = STAND_ON_CLEARANCE * p.min_cpa_m;
        let (rel, v_target) = (a.prediction.rel, a.track.velocity);
        let memory = self.memory.entry(a.track.id).or_default();
        let still_good = memory.stand_on.and_then(|s| s.chosen).filter(|m| {
            let (tcpa, dcpa, v_rel) = cpa_on_heading(rel, v_target, m.heading_rad, m.surge_mps);
            dcpa >= p.min_cpa_m && v_rel >= colreg::MIN_CLOSING_SPEED_MPS && tcpa <= max_tcpa_s
        });
        let m = still_good.unwrap_or_else(|| {
            let (heading_rad, surge_mps) =
                stand_on_action(held, rel, v_target, &speeds, clearance, max_tcpa_s);
            Manoeuvre {
                heading_rad,
                surge_mps,
            }
        });
        if let Some(s) = memory.stand_on.as_mut() {
            s.chosen = Some(m);
        }
        (m.heading_rad, m.surge_mps)
    }

    /// Near a hazard: the blend towards the field, sliding along it when the path leads into
    /// it ([`slide_heading`]), and the slowdown towards u_grounding. Returns the side latched.
    fn grounding_reference(&self, input: &StepInput, field: &Field) -> (f64, f64, Option<f64>) {
        let p = self.params;
        let (psi_los, u_sp) = (input.psi_los_rad, input.u_sp_mps);
        let w = 1.0 - field.ground_m / p.r_grounding_m;
        let alpha = field.alpha();
        let (heading, side) = if p.slide_along_hazards {
            slide_heading(alpha, psi_los, p.gamma_rad, w, self.slide_side)
        } else {
            (wrap_pi(psi_los + w * wrap_pi(alpha - psi_los)), None)
        };
        (
            heading,
            (1.0 - w) * u_sp + w * p.u_grounding_mps.min(u_sp),
            side,
        )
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

/// A give-way plan is held while it still passes every ship it is for at this fraction of
/// `pass_cpa_m`: planned afresh at every step, noise on the tracks would swing it about.
const HOLD_FRACTION: f64 = 0.75;

/// Overtaking, the boat approaches the line at the lateral offset over this distance \[m\]
/// (about 20 boat lengths: from the path, a 45 deg turn at most).
const OVERTAKE_LOOKAHEAD_M: f64 = 200.0;

/// A planned manoeuvre keeps off the nearby hazards over this look-ahead \[s\].
const HAZARD_LOOK_AHEAD_S: f64 = 60.0;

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

/// Course over ground of a velocity (N, E) \[rad\].
fn course_of(velocity: [f64; 2]) -> f64 {
    velocity[1].atan2(velocity[0])
}

/// Of two courses, the one further clockwise (to starboard) of the other.
fn starboard_most(a: f64, b: f64) -> f64 {
    if wrap_pi(b - a) > 0.0 {
        b
    } else {
        a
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
