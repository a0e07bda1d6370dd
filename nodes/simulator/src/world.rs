//! The hockey world: a rapier3d scene with a kinematically driven stick and two pucks.
//!
//! Frame: z up, the floor is the plane z = 0, the robot's A1 axis passes through x = y = 0.
//! The arm is a stiff position-controlled robot: at every physics step its joint positions are
//! interpolated from the commanded trajectory, forward kinematics gives the stick pose, and the
//! stick (the only part of the arm that collides) is moved there as a kinematic body, so it
//! pushes the pucks with the trajectory's own velocity.
//!
//! The world is built once. Every strike starts from a snapshot of the freshly built physics
//! state (no contacts, no warm-start caches), so a strike's result depends only on its inputs
//! (trajectory, target puck position), bit for bit, whatever was simulated before.

use nalgebra::Isometry3;
use rand::Rng;
use rapier3d::prelude::{
    BroadPhaseBvh, CCDSolver, CoefficientCombineRule, ColliderBuilder, ColliderSet,
    ImpulseJointSet, IntegrationParameters, IslandManager, MultibodyJointSet, NarrowPhase,
    PhysicsPipeline, RigidBodyBuilder, RigidBodyHandle, RigidBodySet, SharedShape, SoftBodySet,
};
use rapier3d::prelude::{Pose, Real, Rotation, Vector};
use robot_model::ModelError;
use robot_model::kinematics::{JointVector, PlacedShape, RobotModel, Shape};
use robot_model::trajectory::ArmTrajectory;

use crate::config::{ContactPair, PuckConfig, SimulatorConfig};
use crate::error::SimError;

/// While both pucks rest, physics is skipped as long as the stick stays this far from them, m
/// (well beyond rapier's 2 cm contact prediction distance plus one step of stick motion).
const QUIET_CLEARANCE_M: f64 = 0.05;

/// How far (rad, per joint) a trajectory's first point may be from the arm's rest pose.
pub const START_TOLERANCE_RAD: f64 = 0.01;

/// Both pucks' floor positions at one instant of a strike.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PuckSample {
    /// Time since the start of the strike, s.
    pub time_s: f64,
    /// Control puck centre (x, y), m.
    pub control_xy_m: [f64; 2],
    /// Target puck centre (x, y), m.
    pub target_xy_m: [f64; 2],
}

/// How a puck finished a strike.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PuckEnd {
    /// Slower than the rest speed at the end.
    AtRest,
    /// Its centre left the play area; it is out of play where it crossed the border.
    LeftArea,
    /// Still moving when the strike hit its time limit.
    Moving,
}

/// Why a strike ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StrikeEnd {
    /// The arm had finished its trajectory and each puck was at rest or out of the area.
    Settled,
    /// The configured maximum strike duration passed first.
    TimeLimit,
}

/// Everything a strike produced.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedStrike {
    /// Puck positions sampled at the configured rate, from t = 0 to the end (always included).
    pub path: Vec<PuckSample>,
    /// Smallest surface gap between the pucks during the strike, m, evaluated at every physics
    /// step: centre distance in the floor plane minus twice the radius, floored at 0 (so 0 means
    /// the control puck touched the target).
    pub min_distance_m: f64,
    /// Control puck centre at the end, m.
    pub control_final_xy_m: [f64; 2],
    /// Target puck centre at the end, m (where it crossed the border if it left the area).
    pub target_final_xy_m: [f64; 2],
    /// How the control puck finished.
    pub control_end: PuckEnd,
    /// How the target puck finished.
    pub target_end: PuckEnd,
    /// Why the strike ended.
    pub end: StrikeEnd,
    /// Simulated duration, s.
    pub duration_s: f64,
    /// When the arm stopped early because the commanded motion would have driven the stick
    /// into the floor (see `strike.floor_stop_depth_m`), s since the start; `None` if it
    /// followed the whole trajectory.
    pub floor_stop_s: Option<f64>,
    /// Highest speed of any point of the stick during the strike, m/s (at most the configured
    /// stick speed limit, up to the first-order accuracy of the slow-down).
    pub peak_stick_speed_m_per_s: f64,
}

/// The parts of the rapier state a strike changes, cloned from a snapshot at each strike start.
#[derive(Clone)]
struct PhysicsState {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd_solver: CCDSolver,
}

/// Where the target puck is between strikes.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TargetPuck {
    xy_m: [f64; 2],
    in_play: bool,
}

/// The simulated hockey world: robot, stick, two pucks, floor. Reused across strikes and
/// episodes.
pub struct HockeyWorld {
    config: SimulatorConfig,
    robot: RobotModel,
    integration: IntegrationParameters,
    gravity: Vector,
    snapshot: PhysicsState,
    live: PhysicsState,
    pipeline: PhysicsPipeline,
    stick: RigidBodyHandle,
    control: RigidBodyHandle,
    target: RigidBodyHandle,
    target_puck: TargetPuck,
    last_strike: Option<SimulatedStrike>,
}

impl HockeyWorld {
    /// Builds the world from a validated configuration and the robot. The target puck starts at
    /// its mean start position.
    pub fn new(config: SimulatorConfig, robot: RobotModel) -> Result<Self, SimError> {
        config.validate()?;
        let rest = &config.scene.arm_rest_positions_rad;
        if let Some((limit, &value)) = robot
            .joint_limits()
            .iter()
            .zip(rest)
            .find(|(limit, value)| !(limit.lower..=limit.upper).contains(*value))
        {
            return Err(ModelError::ConfigValue {
                key: "scene.arm_rest_positions_rad",
                value,
                reason: if limit.lower < value {
                    "above a joint's upper limit"
                } else {
                    "below a joint's lower limit"
                },
            }
            .into());
        }
        let materials = ColliderMaterials::new(&config);
        let puck = &config.puck;
        let mut state = PhysicsState {
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd_solver: CCDSolver::new(),
        };

        let floor = ColliderBuilder::new(SharedShape::halfspace(Vector::Z));
        state.colliders.insert(materials.floor.apply(floor));
        for shape in robot.scene_shapes() {
            state
                .colliders
                .insert(materials.scene.apply(collider_builder(shape)));
        }

        let stick = state.bodies.insert(
            RigidBodyBuilder::kinematic_position_based()
                .pose(to_rapier_pose(
                    &robot.stick_pose(&config.scene.arm_rest_positions_rad),
                ))
                .can_sleep(false),
        );
        for shape in robot.stick_shapes() {
            state.colliders.insert_with_parent(
                materials.stick.apply(collider_builder(shape)),
                stick,
                &mut state.bodies,
            );
        }

        let mut insert_puck = |xy: [f64; 2]| {
            let body = state.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .translation(puck_translation(xy, puck.height_m))
                    .enabled_rotations(false, false, true)
                    .can_sleep(false),
            );
            let upright =
                Pose::from_rotation(Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2));
            let collider =
                ColliderBuilder::cylinder((puck.height_m / 2.0) as Real, puck.radius_m as Real)
                    .position(upright)
                    .mass(puck.mass_kg as Real);
            state.colliders.insert_with_parent(
                materials.puck.apply(collider),
                body,
                &mut state.bodies,
            );
            body
        };
        let control = insert_puck(config.scene.control_home_xy_m);
        let target_start = config.scene.target_start_mean_xy_m;
        let target = insert_puck(target_start);

        let integration = IntegrationParameters {
            dt: (1.0 / config.physics.rate_hz) as Real,
            num_solver_iterations: config.physics.solver_iterations as usize,
            ..IntegrationParameters::default()
        };
        let gravity = Vector::new(0.0, 0.0, -config.physics.gravity_m_per_s2 as Real);
        Ok(Self {
            robot,
            integration,
            gravity,
            live: state.clone(),
            snapshot: state,
            pipeline: PhysicsPipeline::new(),
            stick,
            control,
            target,
            target_puck: TargetPuck {
                xy_m: target_start,
                in_play: true,
            },
            last_strike: None,
            config,
        })
    }

    /// The configuration the world was built with.
    pub fn config(&self) -> &SimulatorConfig {
        &self.config
    }

    /// The robot model (kinematics and limits).
    pub fn robot(&self) -> &RobotModel {
        &self.robot
    }

    /// Joint positions of the arm between strikes: its rest pose, rad.
    pub fn rest_positions(&self) -> JointVector {
        self.config.scene.arm_rest_positions_rad
    }

    /// Where the target puck rests now, m.
    pub fn target_xy_m(&self) -> [f64; 2] {
        self.target_puck.xy_m
    }

    /// Whether the target puck is still inside the play area.
    pub fn target_in_play(&self) -> bool {
        self.target_puck.in_play
    }

    /// The result of the latest strike, if any.
    pub fn last_strike(&self) -> Option<&SimulatedStrike> {
        self.last_strike.as_ref()
    }

    /// Draws a target start position: the configured mean plus N(0, std dev) per axis, from a
    /// seed drawn from `rng` (see [`Self::target_start_from_seed`]).
    pub fn sample_target_start<R: Rng + ?Sized>(&self, rng: &mut R) -> [f64; 2] {
        self.target_start_from_seed(rng.random())
    }

    /// The target puck's start drawn from a seed (what a `ResetPuck` request with `sample`
    /// carries): the same seed gives the same start, in process and over DDS.
    pub fn target_start_from_seed(&self, seed: u64) -> [f64; 2] {
        self.config.scene.target_start_from_seed(seed)
    }

    /// Starts an episode: puts the target puck at `target_xy_m` (at rest). The control puck is
    /// put home before every strike anyway.
    pub fn reset_episode(&mut self, target_xy_m: [f64; 2]) {
        self.target_puck = TargetPuck {
            xy_m: target_xy_m,
            in_play: self.config.scene.area.contains(target_xy_m),
        };
        self.last_strike = None;
    }

    /// Runs one strike: the control puck is put at its home, the arm executes `trajectory` from
    /// its rest pose, and the simulation runs until both pucks rest or left the area (or the
    /// time limit). Afterwards the target puck stays where it ended, the arm is back at rest.
    pub fn strike(&mut self, trajectory: &ArmTrajectory) -> Result<SimulatedStrike, SimError> {
        trajectory.check_limits(&self.robot)?;
        self.check_start(trajectory)?;
        let puck = self.config.puck.clone();
        let home = self.config.scene.control_home_xy_m;
        let target_start = self.target_puck;
        let gap = |a: [f64; 2], b: [f64; 2]| {
            ((a[0] - b[0]).hypot(a[1] - b[1]) - 2.0 * puck.radius_m).max(0.0)
        };
        if target_start.in_play && gap(home, target_start.xy_m) <= 0.0 {
            return Err(SimError::HomeOccupied {
                x: target_start.xy_m[0],
                y: target_start.xy_m[1],
            });
        }

        self.live.clone_from(&self.snapshot);
        let bodies = &mut self.live.bodies;
        bodies[self.control].set_position(
            Pose::from_translation(puck_translation(home, puck.height_m)),
            true,
        );
        let target = &mut bodies[self.target];
        target.set_position(
            Pose::from_translation(puck_translation(target_start.xy_m, puck.height_m)),
            true,
        );
        target.set_enabled(target_start.in_play);
        bodies[self.stick].set_position(
            to_rapier_pose(&self.robot.stick_pose(&trajectory.position_at(0.0))),
            true,
        );

        let strike_config = self.config.strike.clone();
        let area = self.config.scene.area.clone();
        let rate_hz = self.config.physics.rate_hz;
        let max_steps = (strike_config.max_duration_s * rate_hz).ceil() as u64;
        let sample_every = ((rate_hz / strike_config.path_sample_rate_hz).round() as u64).max(1);

        let mut control = PuckTrack::new(home, true);
        let mut target = PuckTrack::new(target_start.xy_m, target_start.in_play);
        let mut path = vec![PuckSample {
            time_s: 0.0,
            control_xy_m: control.xy_m,
            target_xy_m: target.xy_m,
        }];
        let mut min_distance_m = gap(control.xy_m, target.xy_m);
        let floor_limit_z = -strike_config.floor_stop_depth_m;
        let step_s = 1.0 / rate_hz;
        let max_step_m = strike_config.max_stick_speed_m_per_s * step_s;
        let mut motion_time_s = 0.0;
        let mut arm_positions = trajectory.position_at(0.0);
        let mut floor_stop_s =
            (self.robot.stick_lowest_z(&arm_positions) < floor_limit_z).then_some(0.0);
        let mut peak_stick_speed_m_per_s: f64 = 0.0;
        let mut stick_parked = false;
        let mut end = StrikeEnd::TimeLimit;
        let mut steps = 0;
        while steps < max_steps {
            steps += 1;
            let time_s = steps as f64 / rate_hz;
            let previous_positions = arm_positions;
            let moving = floor_stop_s.is_none() && motion_time_s < trajectory.duration();
            if moving {
                let (next_time_s, commanded) = self.speed_limited_step(
                    trajectory,
                    &arm_positions,
                    motion_time_s,
                    step_s,
                    max_step_m,
                );
                if self.robot.stick_lowest_z(&commanded) < floor_limit_z {
                    floor_stop_s = Some(time_s);
                } else {
                    let moved_m = self.robot.stick_displacement(&arm_positions, &commanded);
                    peak_stick_speed_m_per_s = peak_stick_speed_m_per_s.max(moved_m / step_s);
                    arm_positions = commanded;
                    motion_time_s = next_time_s;
                }
            }
            // While both pucks rest and the stick is well clear of them, nothing can happen:
            // only the arm moves, and rapier is not stepped.
            let quiet = !control.moving()
                && !target.moving()
                && self.stick_clear_of([&control, &target], &arm_positions, &puck);
            if quiet {
                stick_parked = true;
            } else {
                let stick = &mut self.live.bodies[self.stick];
                if stick_parked {
                    stick.set_position(
                        to_rapier_pose(&self.robot.stick_pose(&previous_positions)),
                        true,
                    );
                    stick_parked = false;
                }
                stick.set_next_kinematic_position(to_rapier_pose(
                    &self.robot.stick_pose(&arm_positions),
                ));
                self.step();
                for (track, handle) in [(&mut control, self.control), (&mut target, self.target)] {
                    track.update(
                        &mut self.live.bodies,
                        handle,
                        &area,
                        strike_config.rest_speed_m_per_s,
                    );
                }
            }
            min_distance_m = min_distance_m.min(gap(control.xy_m, target.xy_m));
            let arm_done = floor_stop_s.is_some() || motion_time_s >= trajectory.duration();
            let settled = arm_done && control.settled() && target.settled();
            if settled {
                end = StrikeEnd::Settled;
            }
            if settled || steps % sample_every == 0 || steps == max_steps {
                path.push(PuckSample {
                    time_s,
                    control_xy_m: control.xy_m,
                    target_xy_m: target.xy_m,
                });
            }
            if settled {
                break;
            }
        }

        self.target_puck = TargetPuck {
            xy_m: target.xy_m,
            in_play: target.end != PuckEnd::LeftArea,
        };
        let result = SimulatedStrike {
            path,
            min_distance_m,
            control_final_xy_m: control.xy_m,
            target_final_xy_m: target.xy_m,
            control_end: control.end,
            target_end: target.end,
            end,
            duration_s: steps as f64 / rate_hz,
            floor_stop_s,
            peak_stick_speed_m_per_s,
        };
        self.last_strike = Some(result.clone());
        Ok(result)
    }

    fn check_start(&self, trajectory: &ArmTrajectory) -> Result<(), SimError> {
        let start = trajectory.position_at(0.0);
        let rest = self.rest_positions();
        match (0..rest.len())
            .find(|&joint| (start[joint] - rest[joint]).abs() > START_TOLERANCE_RAD)
        {
            None => Ok(()),
            Some(joint) => Err(SimError::StartAwayFromRest {
                joint: self.robot.joint_limits()[joint].name.clone(),
                start: start[joint],
                rest: rest[joint],
            }),
        }
    }

    /// Advances the trajectory time by one physics step, or less where the stick would move
    /// faster than allowed; returns the new trajectory time and the commanded positions.
    fn speed_limited_step(
        &self,
        trajectory: &ArmTrajectory,
        current: &JointVector,
        motion_time_s: f64,
        step_s: f64,
        max_step_m: f64,
    ) -> (f64, JointVector) {
        let mut advance_s = step_s;
        let mut commanded = trajectory.position_at(motion_time_s + advance_s);
        // First-order scaling, repeated to correct for the path's curvature.
        for _ in 0..4 {
            let moved_m = self.robot.stick_displacement(current, &commanded);
            if moved_m <= max_step_m {
                break;
            }
            advance_s *= max_step_m / moved_m;
            commanded = trajectory.position_at(motion_time_s + advance_s);
        }
        (motion_time_s + advance_s, commanded)
    }

    /// Whether the stick, at `positions`, is farther than [`QUIET_CLEARANCE_M`] from every puck
    /// in play.
    fn stick_clear_of(
        &self,
        pucks: [&PuckTrack; 2],
        positions: &JointVector,
        puck: &PuckConfig,
    ) -> bool {
        let (low, high) = self.robot.stick_bounds(positions);
        if low.z > puck.height_m + QUIET_CLEARANCE_M {
            return true;
        }
        pucks
            .iter()
            .filter(|track| track.end != PuckEnd::LeftArea)
            .all(|track| {
                let [x, y] = track.xy_m;
                let dx = (low.x - x).max(x - high.x).max(0.0);
                let dy = (low.y - y).max(y - high.y).max(0.0);
                dx.hypot(dy) > puck.radius_m + QUIET_CLEARANCE_M
            })
    }

    fn step(&mut self) {
        let state = &mut self.live;
        self.pipeline.step(
            self.gravity,
            &self.integration,
            &mut state.islands,
            &mut state.broad_phase,
            &mut state.narrow_phase,
            &mut state.bodies,
            &mut state.colliders,
            &mut state.impulse_joints,
            &mut state.multibody_joints,
            &mut state.soft_bodies,
            &mut state.ccd_solver,
            &(),
            &(),
        );
    }
}

/// Running state of one puck during a strike.
struct PuckTrack {
    xy_m: [f64; 2],
    end: PuckEnd,
}

impl PuckTrack {
    fn new(xy_m: [f64; 2], in_play: bool) -> Self {
        let end = if in_play {
            PuckEnd::AtRest
        } else {
            PuckEnd::LeftArea
        };
        Self { xy_m, end }
    }

    /// Reads the puck after a step; a puck whose centre left the area is taken out of play.
    fn update(
        &mut self,
        bodies: &mut RigidBodySet,
        handle: RigidBodyHandle,
        area: &crate::config::AreaConfig,
        rest_speed_m_per_s: f64,
    ) {
        if self.end == PuckEnd::LeftArea {
            return;
        }
        let body = &mut bodies[handle];
        let position = body.translation();
        self.xy_m = [f64::from(position.x), f64::from(position.y)];
        if !area.contains(self.xy_m) {
            self.end = PuckEnd::LeftArea;
            body.set_enabled(false);
        } else if f64::from(body.linvel().length()) < rest_speed_m_per_s {
            self.end = PuckEnd::AtRest;
        } else {
            self.end = PuckEnd::Moving;
        }
    }

    fn moving(&self) -> bool {
        self.end == PuckEnd::Moving
    }

    fn settled(&self) -> bool {
        !self.moving()
    }
}

/// Per-collider friction and restitution chosen so that rapier's `Multiply` combine rule
/// yields exactly the configured value for every pair: the puck's coefficient is the square
/// root of the puck-puck value, every other material's is its pair value divided by the puck's.
struct ColliderMaterials {
    puck: Material,
    floor: Material,
    stick: Material,
    scene: Material,
}

#[derive(Clone, Copy)]
struct Material {
    friction: Real,
    restitution: Real,
}

impl ColliderMaterials {
    fn new(config: &SimulatorConfig) -> Self {
        let contacts = &config.contacts;
        let puck_friction = contacts.puck_puck.friction.sqrt();
        let puck_restitution = contacts.puck_puck.restitution.sqrt();
        let against_puck = |pair: &ContactPair| Material {
            friction: (pair.friction / puck_friction) as Real,
            restitution: (pair.restitution / puck_restitution) as Real,
        };
        Self {
            puck: Material {
                friction: puck_friction as Real,
                restitution: puck_restitution as Real,
            },
            floor: against_puck(&contacts.puck_floor),
            stick: against_puck(&contacts.puck_stick),
            scene: against_puck(&contacts.puck_scene),
        }
    }
}

impl Material {
    fn apply(self, builder: ColliderBuilder) -> ColliderBuilder {
        builder
            .friction(self.friction)
            .friction_combine_rule(CoefficientCombineRule::Multiply)
            .restitution(self.restitution)
            .restitution_combine_rule(CoefficientCombineRule::Multiply)
    }
}

fn puck_translation([x, y]: [f64; 2], height_m: f64) -> Vector {
    Vector::new(x as Real, y as Real, (height_m / 2.0) as Real)
}

/// A URDF collision shape as a rapier collider (parry cylinders run along y, URDF ones along z).
fn collider_builder(placed: &PlacedShape) -> ColliderBuilder {
    let mut pose = placed.pose;
    let builder = match placed.shape {
        Shape::Cuboid { half_extents } => ColliderBuilder::cuboid(
            half_extents[0] as Real,
            half_extents[1] as Real,
            half_extents[2] as Real,
        ),
        Shape::Cylinder {
            radius,
            half_length,
        } => {
            pose *=
                nalgebra::UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
            ColliderBuilder::cylinder(half_length as Real, radius as Real)
        }
        Shape::Sphere { radius } => ColliderBuilder::ball(radius as Real),
    };
    builder.position(to_rapier_pose(&pose))
}

/// nalgebra (f64) pose to rapier's glam (f32) pose, through plain numbers.
fn to_rapier_pose(pose: &Isometry3<f64>) -> Pose {
    let t = pose.translation.vector;
    let q = pose.rotation.quaternion();
    Pose::from_parts(
        Vector::new(t.x as Real, t.y as Real, t.z as Real),
        Rotation::from_xyzw(q.i as Real, q.j as Real, q.k as Real, q.w as Real).normalize(),
    )
}
