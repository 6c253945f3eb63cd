//! The roll-plane vehicle as a generic Davies coupling network (docs/model.md), built at the
//! current pose: the reference that the simulation's closed-form step is checked against
//! (`tests/vehicle.rs`), and the way to get every joint reaction of a pose.
//!
//! Bodies: ground, chassis, and per side LCA, UCA, upright, push rod, rocker, strut cylinder
//! and rod. Couplings: revolutes at the hardpoints, the strut as a prismatic between cylinder
//! and rod, and the tire contact as a composite revolute (camber) + lateral prismatic (slip)
//! between ground and upright, whose one passive constraint is the normal force. Loads:
//! gravity and the d'Alembert force at the CG, the VSA forces on rocker and chassis. Known
//! active efforts: the tires' lateral forces on the slip prismatics. Unknown actuators: the
//! two strut forces.

use super::corner::{P2, rotate};
use super::model::{GRAVITY, VehicleModel};
use super::quasi_static::step::{State, StepOutputs};
use crate::davies::{
    Freedom, FreedomRef, KinematicSolver, Load, Network, NetworkBuilder, StaticSolver, StaticSpec,
};
use crate::error::Result;

/// The network at one pose with the indices needed to read it.
pub struct RollPlaneNetwork {
    /// The network.
    pub network: Network,
    /// The strut prismatics (left, right): push-apart strut force is their effort.
    pub struts: [FreedomRef; 2],
    /// The tire slip prismatics (left, right).
    pub slips: [FreedomRef; 2],
    /// Global constraint index of each tire's normal force.
    pub normals: [usize; 2],
    /// Body indices of the chassis and the rockers.
    chassis: usize,
    rockers: [usize; 2],
    /// Road-frame points of the CG and the VSA eyes (rocker, chassis) per side.
    cg: [f64; 2],
    vsa_eyes: [[[f64; 2]; 2]; 2],
}

/// The statics of one pose by the generic network.
#[derive(Debug, Clone, Copy)]
pub struct NetworkStatics {
    /// Strut forces (push-apart positive) \[N\].
    pub strut_force_n: [f64; 2],
    /// Normal forces \[N\].
    pub normal_force_n: [f64; 2],
    /// Residual norm of the cut-set law.
    pub residual: f64,
    /// Whether the solve reported `ok`.
    pub ok: bool,
}

impl RollPlaneNetwork {
    /// Build the network at `state` (the pose and CG come from `outputs` of the same state).
    pub fn at(model: &VehicleModel, state: &State, outputs: &StepOutputs) -> Result<Self> {
        let corner = &model.corner;
        let poses = [corner.pose(state.strut_m[0]), corner.pose(state.strut_m[1])];
        let [Ok(left), Ok(right)] = poses else {
            return Err(crate::Error::Physics("the pose is out of travel".into()));
        };
        let roll = outputs.roll_rad;
        let offset = P2::new(outputs.contact_y_m[0], 0.0) - rotate(left.contact, roll);
        let ground = |side: usize, p: P2| {
            let p = if side == 0 { p } else { P2::new(-p.x, p.y) };
            let g = rotate(p, roll) + offset;
            [g.x, g.y]
        };
        let mut b = NetworkBuilder::new().body("ground").body("chassis");
        let mut vsa_eyes = [[[0.0; 2]; 2]; 2];
        for (side, pose) in [(0, &left), (1, &right)] {
            let s = ["l", "r"][side];
            let n = |x: &str| format!("{x}_{s}");
            for body in ["lca", "uca", "upright", "pushrod", "rocker", "cyl", "rod"] {
                b = b.body(&n(body));
            }
            let j = &pose.joints;
            let at = |p: P2| ground(side, p);
            let strut_rocker = at(j.strut_rocker);
            let strut_chassis = at(corner.strut_chassis);
            let direction = [
                strut_chassis[0] - strut_rocker[0],
                strut_chassis[1] - strut_rocker[1],
            ];
            let contact = at(pose.contact);
            b = b
                .revolute(&n("ch_lca"), "chassis", &n("lca"), at(corner.lca_inner))
                .revolute(&n("ch_uca"), "chassis", &n("uca"), at(corner.uca_inner))
                .revolute(&n("lbj"), &n("lca"), &n("upright"), at(j.lca_outer))
                .revolute(&n("ubj"), &n("uca"), &n("upright"), at(j.uca_outer))
                .revolute(&n("pr_lca"), &n("lca"), &n("pushrod"), at(j.pushrod_lca))
                .revolute(
                    &n("pr_rk"),
                    &n("pushrod"),
                    &n("rocker"),
                    at(j.pushrod_rocker),
                )
                .revolute(
                    &n("rk_pivot"),
                    "chassis",
                    &n("rocker"),
                    at(corner.rocker_pivot),
                )
                .revolute(&n("rk_cyl"), &n("rocker"), &n("cyl"), strut_rocker)
                .prismatic(&n("strut"), &n("cyl"), &n("rod"), strut_rocker, direction)
                .revolute(&n("rod_ch"), &n("rod"), "chassis", strut_chassis)
                .composite(
                    &n("tire"),
                    "ground",
                    &n("upright"),
                    vec![
                        Freedom::Revolute { at: contact },
                        Freedom::Prismatic {
                            at: contact,
                            direction: [1.0, 0.0],
                        },
                    ],
                );
            vsa_eyes[side] = [at(j.vsa_rocker), at(corner.vsa_chassis)];
        }
        let network = b.build()?;
        let coupling = |name: &str| {
            network
                .coupling_index(name)
                .expect("the roll-plane network names its couplings")
        };
        let body = |name: &str| network.body_index(name).expect("named body");
        let freedom = |name: &str, k: usize| FreedomRef {
            coupling: coupling(name),
            freedom: k,
        };
        let normal = |name: &str| network.constraints_of(coupling(name)).start;
        let cg = rotate(P2::new(model.cg[0], model.cg[1]), roll) + offset;
        Ok(Self {
            struts: [freedom("strut_l", 0), freedom("strut_r", 0)],
            slips: [freedom("tire_l", 1), freedom("tire_r", 1)],
            normals: [normal("tire_l"), normal("tire_r")],
            chassis: body("chassis"),
            rockers: [body("rocker_l"), body("rocker_r")],
            cg: [cg.x, cg.y],
            vsa_eyes,
            network,
        })
    }

    /// Solve the statics with the tire lateral forces, a_y and VSA forces of `outputs`.
    pub fn statics(&self, model: &VehicleModel, outputs: &StepOutputs) -> NetworkStatics {
        let m = model.axle_mass_kg;
        let mut spec = StaticSpec::actuators(self.struts.to_vec());
        spec.known = self.slips.to_vec();
        let mut solver = StaticSolver::new(&self.network, spec);
        let mut loads = vec![
            Load::force(self.chassis, self.cg, [0.0, -m * GRAVITY]),
            Load::force(self.chassis, self.cg, [-m * outputs.ay_mps2, 0.0]),
        ];
        for side in 0..2 {
            let [rocker_eye, chassis_eye] = self.vsa_eyes[side];
            let d = [
                rocker_eye[0] - chassis_eye[0],
                rocker_eye[1] - chassis_eye[1],
            ];
            let length = d[0].hypot(d[1]);
            if length > 0.0 && outputs.vsa_force_n[side] != 0.0 {
                let f = outputs.vsa_force_n[side] / length;
                loads.push(Load::force(
                    self.rockers[side],
                    rocker_eye,
                    [f * d[0], f * d[1]],
                ));
                loads.push(Load::force(
                    self.chassis,
                    chassis_eye,
                    [-f * d[0], -f * d[1]],
                ));
            }
        }
        let solution = solver.solve(&self.network, &outputs.lateral_force_n, &loads);
        NetworkStatics {
            strut_force_n: [solution.actuators[0], solution.actuators[1]],
            normal_force_n: [
                solution.reactions[self.normals[0]],
                solution.reactions[self.normals[1]],
            ],
            residual: solution.residual,
            ok: solution.status.is_ok(),
        }
    }

    /// Chassis roll rate from the network's circuit law with the strut rates and the left
    /// contact's lateral slide as primaries [rad/s].
    pub fn roll_rate(&self, strut_rates: [f64; 2], left_slide: f64) -> f64 {
        let primaries = [self.struts[0], self.struts[1], self.slips[0]];
        let mut solver = KinematicSolver::new(&self.network, &primaries);
        let k = solver.solve(&self.network, &[strut_rates[0], strut_rates[1], left_slide]);
        k.body_twists[self.chassis].omega()
    }
}
