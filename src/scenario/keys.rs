//! Every key a study file accepts, declared once with its type, unit, default, allowed values
//! and meaning. docs/reference.md is printed from this list (`drivelanes scenarios
//! --reference`), validation takes a key's allowed values and unit from it for its messages, and
//! tests/schema_reference.rs checks it against the serde schema both ways: every key the schema
//! accepts is here, and nothing else is.
//!
//! A path is dotted; `[]` is an element of a list of tables, `NAME` a name the study chooses, and
//! `{a,b}` alternatives that share the entry. `when` lists the values of the enclosing table's
//! tag (`kind`, or `model` for `turbine.aero`) under which the key exists; empty: always.

/// One study key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Key {
    pub path: &'static str,
    pub when: &'static str,
    pub kind: &'static str,
    pub unit: &'static str,
    pub default: &'static str,
    pub allowed: &'static str,
    pub about: &'static str,
}

const fn k(
    path: &'static str,
    when: &'static str,
    kind: &'static str,
    unit: &'static str,
    default: &'static str,
    allowed: &'static str,
    about: &'static str,
) -> Key {
    Key {
        path,
        when,
        kind,
        unit,
        default,
        allowed,
        about,
    }
}

const REQ: &str = "required";
const NUM: &str = "number";
const INT: &str = "integer";
const TEXT: &str = "text";
const BOOL: &str = "true or false";
const NUMS: &str = "list of numbers";
const TEXTS: &str = "list of text";
const POS: &str = "> 0";
const NONNEG: &str = ">= 0";
const STAGE: &str = "planetary,parallel";
const IEC: &str = "iec_turbulence,ar,ar1";
const BENDING_BEARINGS: &str =
    "drivetrain.stages[].bending.{pinion_bearing,wheel_bearing,sun_bearing,planet_bearing,carrier_bearing}";

/// The study's top-level tables in the order the reference lists them, with what each is for.
pub const SECTIONS: &[(&str, &str)] = &[
    ("study", "The study's name, seed, duration and time step."),
    ("turbine", "The rotor: its size, inertia, air density and aerodynamics, and the published turbine whose values apply where the study leaves them out."),
    ("drivetrain", "The gearbox from the main shaft to the generator: stages from the rotor side, couplings, the generator model, the brake and a torque limiter (docs/model.md gives the equations)."),
    ("controller", "Jonkman's NREL 5 MW baseline controller (DISCON; reference/excitation_models.md 2.4(a)). With `turbine.reference = \"nrel5mw\"` every key defaults to its published value; without it every key must be given."),
    ("wind", "The hub-height wind each case sees, synthesised on the host in f64 per case, or read from files (the decoupled method)."),
    ("designs", "Generator designs: torque ripple added to the controller's demand, T = T_ctrl + s sum_j A_j cos(o_j theta_e + phi_j)."),
    ("variants", "Drivetrain variants: partial studies merged over the base study, each its own LaneProgram."),
    ("matrix", "The case matrix: variant x design x seed x wind speed x turbulence intensity x fault, in that order."),
    ("site", "The lifetime mean-wind distribution that weights `matrix.wind_bins`."),
    ("faults", "Grid faults and manoeuvres, one more axis of the matrix; times from the case's start, in whole steps. A fault is checked where `matrix.faults` names it."),
    ("guards", "Physical bounds tested at every step of every case; a case that leaves one is marked nonphysical and has no damage rows."),
    ("ldd", "Load-duration distributions."),
    ("series", "Time series of the `--series` cases, their spectra and OpenFAST files."),
    ("run", "Batches and chunks: how cases are integrated together."),
    ("fatigue", "How every case is rated: ISO 6336 gears, ISO 281 bearings, rainflow DELs of shafts, and the lifetime weighting (docs/model.md has the formulas and sources)."),
    ("lifetime", "The design load spectrum beyond production (IEC 61400-1's fatigue load cases): named event classes, each a fault of `matrix.faults` counted by occurrences (start-ups, stops, grid faults) or hours (idling), added to production's wind-bin weighting in the lifetime, its verdict and `fleet` (docs/model.md, Lifetime). Production is the `none` cases over `fatigue.design_life_years` at `fatigue.availability`; a fault no class counts is rated per case only."),
    ("rotor_support", "The rotor and its main shaft as one rigid body on its bearings (two main bearings, or a main bearing and the gearbox's torque arms): the rotor's weight at the hub, its thrust along the shaft and its gyroscopic moment load them; each support's normal, lateral, axial and radial forces are channels (docs/model.md). Absent: a drivetrain that carries torque only."),
    ("uncertain", "Values no source gives (the (U) values of the shipped studies), each drawn once per seed from a distribution. A key is the study key it replaces, quoted: a number of `turbine`, `drivetrain`, `controller`, `wind`, `faults`, `fatigue`, `guards`, `rotor_support` or `platform` (stage keys by the stage's name, `\"drivetrain.stages.hss.pinion_inertia_kgm2\"`; an element of a list of numbers as `\"drivetrain.stiffness_harmonics[0]\"`) that no variant sets; the study must be valid at both ends of its range. Each seed's draws run as that seed's own LaneProgram per variant. The run writes `draws/` (seed, key, value) and `sensitivity/`: each headline change's first-order index and rank correlation against every key and the change at the key's ends (docs/model.md, Uncertain inputs)."),
    ("platform", "A floating platform (spar buoy) with the tower and nacelle as one rigid body in six DOFs about its centre of mass: hydrostatic restoring, added mass, linear damping and a mooring table; the thrust drives its surge and pitch and its rates make the rotor's gyroscopic moment (paper 002). Absent: a fixed base."),
];

pub const KEYS: &[Key] = &[
    // [study]
    k("study.name", "", TEXT, "", REQ, "letters, digits, `-_.`, not starting with `.`", "names the output folder `results/<name>/<UTC time>/`"),
    k("study.description", "", TEXT, "", "empty", "any", "free text"),
    k("study.seed", "", INT, "", REQ, ">= 0", "the study seed: every random stream derives from it and the case"),
    k("study.duration_s", "", NUM, "s", REQ, "> 0, a whole number of time steps", "simulated time per case"),
    k("study.time_step_s", "", NUM, "s", REQ, "> 0, dividing the wind sample period, below every variant's RK4 stability limit", "the fixed RK4 step"),
    k("study.transient_s", "", NUM, "s", REQ, ">= 0, a whole number of steps, below `duration_s`", "start-up time left out of statistics, LDDs and damage"),
    // [turbine]
    k("turbine.reference", "", TEXT, "", "none", "`nrel5mw`", "the published turbine whose values apply where the study leaves them out: the DISCON controller, the gearbox bearings of `fatigue.bearings`, the decoupled speed loop; `check` lists those taken"),
    k("turbine.rotor_radius_m", "", NUM, "m", REQ, POS, "R in lambda = Omega R / V and T = 1/2 rho pi R^3 Cq V^2"),
    k("turbine.air_density_kgpm3", "", NUM, "kg/m^3", REQ, POS, "rho"),
    k("turbine.rotor_inertia_kgm2", "", NUM, "kg m^2", REQ, POS, "rotor (hub and blades) about the shaft"),
    k("turbine.aero.model", "cq_table,cp_csv,heier", TEXT, "", REQ, "`cq_table`, `cp_csv`, `heier`", "the aerodynamic torque: `cq_table` reads Cq(TSR, pitch) in ROSCO's `Cp_Ct_Cq.*.txt` format, `cp_csv` a Cp(TSR, pitch) CSV, `heier` Heier's analytic Cp"),
    k("turbine.aero.file", "cq_table,cp_csv", TEXT, "", REQ, "a path, relative to the study file", "the table's file"),
    k("turbine.aero.tsr_scale", "heier", NUM, "1", "1", POS, "scales the tip-speed ratio of Heier's Cp formula to the rotor"),
    // [drivetrain]
    k("drivetrain.main_shaft.stiffness_nm_per_rad", "", NUM, "N m/rad", REQ, POS, "the main (low-speed) shaft's torsional stiffness"),
    k("drivetrain.main_shaft.damping_nms_per_rad", "", NUM, "N m s/rad", "none", "one of this and `damping_ratio`, >= 0", "its damping"),
    k("drivetrain.main_shaft.damping_ratio", "", NUM, "1", "none", "one of this and `damping_nms_per_rad`, 0 to 1", "its damping as a ratio of critical damping of the shaft's own two-body mode"),
    k("drivetrain.mesh_damping_ratio", "", NUM, "1", REQ, "0 to 1", "viscous damping of each mesh, as a ratio of critical damping of its own two-body mode"),
    k("drivetrain.backlash_m", "", NUM, "m", REQ, NONNEG, "normal backlash of every mesh, a symmetric dead zone along the line of action (j_n / cos(beta_b))"),
    k("drivetrain.stiffness_harmonics", "", NUMS, "1", "[]", "up to 3 fractions of the mean, summing below 1", "mesh stiffness k(phi) = k_mean (1 + sum_h a_h sin(h (phi + the mesh's offset))) on the mesh phase, orders 1, 2, 3 (paper 002, eq. 4): every mesh's unless its stage gives its own or its stiffness comes from the gear geometry"),
    k("drivetrain.stages[].kind", STAGE, TEXT, "", REQ, "`planetary`, `parallel`", "`planetary`: fixed ring, carrier in, sun out, ratio 1 + z_ring / z_sun; `parallel`: wheel in, pinion out, ratio z_wheel / z_pinion. Stages run from the rotor to the generator; the last one's output is the high-speed shaft"),
    k("drivetrain.stages[].name", STAGE, TEXT, "", REQ, "unique among the stages", "the stage's name in channel and component names (a parallel stage's gears are `NAME_pinion` and `NAME_wheel`)"),
    k("drivetrain.stages[].planets", "planetary", INT, "", REQ, "1 to 12", "planets, equally spaced; each is a DOF"),
    k("drivetrain.stages[].{teeth_sun,teeth_planet,teeth_ring}", "planetary", INT, "", REQ, ">= 5, `teeth_ring` > `teeth_sun`", "tooth counts"),
    k("drivetrain.stages[].{teeth_wheel,teeth_pinion}", "parallel", INT, "", REQ, ">= 5", "tooth counts"),
    k("drivetrain.stages[].normal_module_m", STAGE, NUM, "m", REQ, "0.1 mm to 200 mm", "normal module m_n; base radii m_n z / (2 cos beta) cos(alpha_t)"),
    k("drivetrain.stages[].pressure_angle_deg", STAGE, NUM, "deg", REQ, "10 to 35", "normal pressure angle"),
    k("drivetrain.stages[].helix_angle_deg", STAGE, NUM, "deg", REQ, "0 to 45", "helix angle beta"),
    k("drivetrain.stages[].centre_distance_m", "planetary", NUM, "m", REQ, ">= 0; above the sun and planet base radii together when the stage bends or has friction", "the planets' orbit radius: each planet's orbital inertia m r^2 is added to the carrier"),
    k("drivetrain.stages[].{carrier_inertia_kgm2,planet_inertia_kgm2,sun_inertia_kgm2}", "planetary", NUM, "kg m^2", REQ, POS, "rotary inertias of the stage's bodies"),
    k("drivetrain.stages[].planet_mass_kg", "planetary", NUM, "kg", REQ, NONNEG, "each planet's mass, for its orbital inertia (> 0 when the stage bends)"),
    k("drivetrain.stages[].{wheel_inertia_kgm2,pinion_inertia_kgm2}", "parallel", NUM, "kg m^2", REQ, POS, "rotary inertias (on the last stage the pinion's includes the HSS body)"),
    k("drivetrain.stages[].{sun_planet_stiffness_npm,ring_planet_stiffness_npm}", "planetary", NUM, "N/m", "from the gear geometry (needs `face_width_m`)", POS, "mean mesh stiffness along the line of action; absent, ISO 6336-1 method B's c_gamma_alpha b (c' with C_M 0.8, C_R 1, C_B from `dedendum_coefficient`; the ring's virtual teeth infinite; tips at `addendum_coefficient` m_n, working pressure angle from `centre_distance_m`), with the harmonics of its single/double contact profile unless the stage gives its own"),
    k("drivetrain.stages[].mesh_stiffness_npm", "parallel", NUM, "N/m", "from the gear geometry (needs `face_width_m`)", POS, "mean mesh stiffness along the line of action; absent, ISO 6336-1 method B's c_gamma_alpha b (c' with C_M 0.8, C_R 1, C_B from `dedendum_coefficient`; centre distance and tips from the profile shifts), with the harmonics of its contact profile (pairs in contact as c' (0.75 n + 0.25), averaged over the overlap ratio) unless the stage gives its own"),
    k("drivetrain.stages[].{profile_shift_pinion,profile_shift_wheel}", "parallel", NUM, "1", "0", "-1 to 1.5", "profile shift coefficients x: the working centre distance (inv alpha_wt = inv alpha_t + 2 (x1 + x2) tan alpha_n / (z1 + z2)), the tips and ISO 6336-1's q' follow from them"),
    k("drivetrain.stages[].addendum_coefficient", STAGE, NUM, "1", "1", "0.5 to 1.5", "tip height over the reference circle h_a / m_n (no tip shortening), for the contact ratio of a stiffness from the geometry"),
    k("drivetrain.stages[].dedendum_coefficient", STAGE, NUM, "1", "1.25 (ISO 53 profile A)", "1 to 1.6", "the basic rack's dedendum h_fP / m_n: ISO 6336-1's basic rack factor C_B = [1 + 0.5 (1.2 - h_fP/m_n)] [1 - 0.02 (20 deg - alpha_n)]"),
    k("drivetrain.stages[].output_shaft.stiffness_nm_per_rad", STAGE, NUM, "N m/rad", "no shaft: the next stage's input is this stage's output", POS, "a shaft from this stage's output to the next stage's input (not on the last stage)"),
    k("drivetrain.stages[].output_shaft.damping_nms_per_rad", STAGE, NUM, "N m s/rad", "none", "one of this and `damping_ratio`, >= 0", "its damping"),
    k("drivetrain.stages[].output_shaft.damping_ratio", STAGE, NUM, "1", "none", "one of this and `damping_nms_per_rad`, 0 to 1", "its damping as a ratio of critical damping of its two-body mode"),
    k("drivetrain.stages[].face_width_m", STAGE, NUM, "m", "none: the stage's gears are not rated", POS, "face width; with it the stage's gears are rated (ISO 6336, `[fatigue]`)"),
    k("drivetrain.stages[].transmission_error_m", STAGE, NUMS, "m", "[]", "up to 3 amplitudes, each within 1 mm", "static transmission error e(phi) = sum_h e_h sin(h (phi + the mesh's offset)): the teeth deflect by delta - e"),
    k("drivetrain.stages[].stiffness_harmonics", STAGE, NUMS, "1", "`drivetrain.stiffness_harmonics`", "up to 3 fractions of the mean, summing below 1", "this stage's mesh-stiffness harmonics (a planetary stage's sun-planet meshes, and its ring-planet meshes unless they have their own); they replace the profile of a stiffness from the geometry"),
    k("drivetrain.stages[].ring_planet_stiffness_harmonics", "planetary", NUMS, "1", "the stage's `stiffness_harmonics`", "up to 3 fractions of the mean, summing below 1", "the ring-planet meshes' stiffness harmonics"),
    k("drivetrain.stages[].friction.coefficient", STAGE, NUM, "1", "no friction", "0 to 1", "Coulomb friction mu |F| along the teeth against the sliding speed (paper 000); a helical bending-torsional planetary stage refuses it"),
    k("drivetrain.stages[].friction.smoothing_speed_mps", STAGE, NUM, "m/s", "1e-3", POS, "sliding speed V0 over which the friction's sign is smoothed, x / (1 + |x|) with x = v_s / V0"),
    k("drivetrain.stages[].bending.{pinion_mass_kg,wheel_mass_kg}", "parallel", NUM, "kg", "torsional stage", POS, "masses of the two gear bodies (with their shafts): with a `bending` table the stage is bending-torsional, its gears translating on their bearings"),
    k("drivetrain.stages[].bending.centre_line_angle_deg", "parallel", NUM, "deg", "0", "any", "direction from the pinion's centre to the wheel's in the transverse plane, from the x axis"),
    k("drivetrain.stages[].bending.{pinion_eccentricity_m,wheel_eccentricity_m}", "parallel", NUM, "m", "0", "0 to 10 mm", "mass-centre offset from the axis: a force m e omega^2 turning with the gear"),
    k("drivetrain.stages[].bending.housing_mass_kg", "parallel", NUM, "kg", "none", POS, "the housing carrying the stage's bearings as a rigid mass: series cases then get its acceleration RMS over 10 Hz to 2 kHz (VDI 3834-1) in `vibration/`"),
    k("drivetrain.stages[].bending.sun_mass_kg", "planetary", NUM, "kg", "torsional stage", POS, "the sun's mass (with its shaft): with a `bending` table the stage is bending-torsional (Lin and Parker 1999, carrier frame); the stage's `planet_mass_kg` must then be > 0"),
    k("drivetrain.stages[].bending.{sun_eccentricity_m,planet_eccentricity_m}", "planetary", NUM, "m", "0", "0 to 10 mm", "mass-centre offsets of the sun and of every planet"),
    k("drivetrain.stages[].bending.carrier_mass_kg", "planetary", NUM, "kg", "none: the carrier's translation is rigid", "> 0, with `carrier_bearing`", "the carrier's mass"),
    k("{BENDING_BEARINGS}.stiffness_npm", STAGE, NUMS, "N/m", REQ, "3 values > 0", "the support's stiffness [x, y, z] (a planet's [radial, tangential, axial]; the sun's and the carrier's x and y equal)"),
    k("{BENDING_BEARINGS}.damping_nspm", STAGE, NUMS, "N s/m", REQ, "3 values >= 0", "the support's damping, in the same directions"),
    k("{BENDING_BEARINGS}.ball.balls", STAGE, INT, "", "a linear support", "3 to 64", "a deep-groove ball bearing in place of the x and y stiffness in the time domain (paper 000; a pinion or wheel bearing only, a sun, planet or carrier bearing refuses it): its balls, in a cage turning at (1 - d cos(a) / D) / 2 of the shaft's speed"),
    k("{BENDING_BEARINGS}.ball.contact_stiffness_npm15", STAGE, NUM, "N/m^1.5", REQ, POS, "one ball's Hertzian contact stiffness K: it pushes back with K delta^1.5"),
    k("{BENDING_BEARINGS}.ball.radial_clearance_m", STAGE, NUM, "m", "0", "0 to 1 mm", "radial clearance c"),
    k("{BENDING_BEARINGS}.ball.ball_diameter_m", STAGE, NUM, "m", REQ, "> 0, below `pitch_diameter_m`", "ball diameter d"),
    k("{BENDING_BEARINGS}.ball.pitch_diameter_m", STAGE, NUM, "m", REQ, POS, "pitch diameter D"),
    k("{BENDING_BEARINGS}.ball.contact_angle_deg", STAGE, NUM, "deg", "0", "0 to 45", "contact angle a"),
    k("drivetrain.coupling.enabled", "", BOOL, "", REQ, BOOL, "false: the generator torque acts on the HSS's own inertia (paper 003's DT1); true: the HSS drives the generator inertia through the coupling's springs and bodies (DT2)"),
    k("drivetrain.coupling.stiffness_nm_per_rad", "", NUMS, "N m/rad", "[]", "values > 0", "the coupling's springs in series, HSS side first"),
    k("drivetrain.coupling.body_inertia_kgm2", "", NUMS, "kg m^2", "[]", "values > 0, one fewer than springs", "the bodies between the springs"),
    k("drivetrain.coupling.damping_ratio", "", NUM, "1", "0", "0 to 1", "damping of each spring's two-body mode"),
    k("drivetrain.generator.inertia_kgm2", "", NUM, "kg m^2", REQ, POS, "the generator's inertia (its own DOF when the coupling is enabled)"),
    k("drivetrain.generator.pole_pairs", "", INT, "", REQ, ">= 1", "the electrical angle is pole_pairs times the generator's mechanical angle; ripple orders refer to it"),
    k("drivetrain.generator.model", "", TEXT, "", "`pmsg`", "`pmsg`, `induction`, `dfig`", "`pmsg`: the controller's demand plus the design's ripple; `induction`: paper 002's slip law T = R_T (omega - omega_sync), saturated at pull-out; `dfig`: the doubly fed induction generator's torque from its stator flux"),
    k("drivetrain.generator.induction.slip_slope_nms_per_rad", "", NUM, "N m s/rad", "required with `model = \"induction\"`", POS, "R_T of the slip law, on the generator shaft"),
    k("drivetrain.generator.induction.sync_speed_rpm", "", NUM, "rpm", "required with `model = \"induction\"`", POS, "synchronous speed"),
    k("drivetrain.generator.induction.pull_out_torque_nm", "", NUM, "N m", "required with `model = \"induction\"`", POS, "the slip law's saturation"),
    k("drivetrain.generator.induction.connect_speed_rpm", "", NUM, "rpm", "0", NONNEG, "connected only above this generator speed"),
    k("drivetrain.generator.dfig.line_voltage_v", "", NUM, "V", "690", POS, "line-to-line stator voltage (defaults: the 2 MW machine of Abad et al. 2011, ch. 3)"),
    k("drivetrain.generator.dfig.grid_frequency_hz", "", NUM, "Hz", "50", POS, "grid frequency"),
    k("drivetrain.generator.dfig.stator_resistance_ohm", "", NUM, "ohm", "2.6e-3", POS, "R_s"),
    k("drivetrain.generator.dfig.stator_leakage_h", "", NUM, "H", "87e-6", POS, "stator leakage inductance"),
    k("drivetrain.generator.dfig.magnetizing_h", "", NUM, "H", "2.5e-3", POS, "magnetising inductance L_m"),
    k("drivetrain.generator.dfig.parameter_power_w", "", NUM, "W", "2e6", POS, "the rating the impedances are for: each is scaled by this over the controller's rated power, keeping the per-unit values"),
    k("drivetrain.generator.dfig.current_bandwidth_radps", "", NUM, "rad/s", "0", ">= 0, at most 1 / time step", "0: ideal rotor-current control; otherwise a first-order lag of this bandwidth"),
    k("drivetrain.brake.torque_nm", "", NUM, "N m", "0 (none)", NONNEG, "the mechanical brake's rating on the generator shaft (emergency stops need it)"),
    k("drivetrain.brake.full_speed_radps", "", NUM, "rad/s", "10", "> `off_speed_radps`", "fully applied above this generator speed"),
    k("drivetrain.brake.off_speed_radps", "", NUM, "rad/s", "1", NONNEG, "released linearly down to this speed (paper 002)"),
    k("drivetrain.torque_limiter.slip_torque_nm", "", NUM, "N m", "no limiter", POS, "a slip coupling in series with one coupling spring (needs `drivetrain.coupling.enabled`): it holds below this torque and slips above it"),
    k("drivetrain.torque_limiter.position", "", TEXT, "", "`hss`", "`hss` (the coupling's first spring) or a coupling spring's name (`coupling2`, ...)", "where it sits"),
    k("drivetrain.torque_limiter.smoothing_speed_radps", "", NUM, "rad/s", "10", "> 0; `check` says the largest the time step allows", "slip speed at which it carries twice its slip torque, T_s (1 + slip speed / this)"),
    // [controller]
    k("controller.sample_period_s", "", NUM, "s", "2.5e-4 (nrel5mw)", "> 0, a whole number of time steps", "the controller's sample period; its outputs are held between samples"),
    k("controller.speed_filter_corner_radps", "", NUM, "rad/s", "1.570796 (nrel5mw)", POS, "first-order low-pass of the generator speed"),
    k("controller.cut_in_speed_radps", "", NUM, "rad/s", "70.16224 (nrel5mw)", POS, "generator speed where region 1 1/2 begins"),
    k("controller.region2_start_radps", "", NUM, "rad/s", "91.21091 (nrel5mw)", POS, "where region 2 begins"),
    k("controller.rated_speed_radps", "", NUM, "rad/s", "121.6805 (nrel5mw)", POS, "where region 2 1/2 ends"),
    k("controller.region2_gain_nm_per_radps2", "", NUM, "N m s^2/rad^2", "2.332287 (nrel5mw)", POS, "T = K omega^2 in region 2"),
    k("controller.region25_slip_percent", "", NUM, "%", "10 (nrel5mw)", POS, "synchronous speed of the region 2 1/2 line"),
    k("controller.rated_power_w", "", NUM, "W", "5296610 (nrel5mw)", POS, "region 3: T = P / omega; also the rated point of guards and LDD ranges"),
    k("controller.max_torque_nm", "", NUM, "N m", "47402.91 (nrel5mw)", POS, "torque saturation"),
    k("controller.max_torque_rate_nmps", "", NUM, "N m/s", "15000 (nrel5mw)", POS, "torque rate limit"),
    k("controller.region3_min_pitch_rad", "", NUM, "rad", "0.01745329 (nrel5mw)", "any", "pitch above which region 3 applies"),
    k("controller.pitch_ref_speed_radps", "", NUM, "rad/s", "122.9096 (nrel5mw)", POS, "the pitch PI's set point"),
    k("controller.pitch_kp_s", "", NUM, "s", "0.01882681 (nrel5mw)", "any", "pitch proportional gain, scheduled by GK = 1 / (1 + theta / KK)"),
    k("controller.pitch_ki", "", NUM, "1", "0.008068634 (nrel5mw)", "any", "pitch integral gain, scheduled likewise"),
    k("controller.pitch_kk_rad", "", NUM, "rad", "0.1099965 (nrel5mw)", POS, "pitch angle at which the gains halve"),
    k("controller.pitch_min_rad", "", NUM, "rad", "0 (nrel5mw)", "below `pitch_max_rad`", "pitch limit; the integrator is clamped to the limits"),
    k("controller.pitch_max_rad", "", NUM, "rad", "1.570796 (nrel5mw)", "above `pitch_min_rad`", "pitch limit (feather)"),
    k("controller.pitch_max_rate_radps", "", NUM, "rad/s", "0.1396263 (nrel5mw)", POS, "pitch rate limit"),
    // [wind]
    k("wind.sample_rate_hz", "", NUM, "Hz", "20", "> 0; its period a whole number of time steps", "rate of the wind series synthesised per case; lanes interpolate linearly between samples"),
    k("wind.model.kind", "constant,sinusoid,iec_turbulence,ar,ar1,file", TEXT, "", REQ, "`constant`, `sinusoid`, `iec_turbulence`, `ar`, `ar1`, `file`", "`constant`: the mean speed; `sinusoid`: paper 001's U [1 - sum a_i cos(w_i t + p_i)]; `iec_turbulence`: IEC 61400-1 normal turbulence by inverse FFT; `ar`: an AR(p) process fitted to the same spectrum; `ar1`: Kaimal's variance as an Ornstein-Uhlenbeck process; `file`: the decoupled method, series from OpenFAST, TurbSim, CSV or Parquet files"),
    k("wind.model.amplitudes", "sinusoid", NUMS, "1", "[0.2, 0.05]", "at least one, fractions of the mean whose magnitudes sum below 1", "a_i"),
    k("wind.model.angular_frequencies_radps", "sinusoid", NUMS, "rad/s", REQ, "one per amplitude, each > 0", "w_i"),
    k("wind.model.random_phase", "sinusoid", BOOL, "", "false", BOOL, "phases p_i drawn from the realisation's stream (else 0)"),
    k("wind.model.turbine_class", IEC, TEXT, "", REQ, "`I`, `II`, `III`", "IEC turbine class: V_ref 50, 42.5, 37.5 m/s; also the lifetime Rayleigh (V_ave = 0.2 V_ref) without `[site]`"),
    k("wind.model.turbulence_category", IEC, TEXT, "", REQ, "`A+`, `A`, `B`, `C`", "IEC turbulence category: I_ref 0.18, 0.16, 0.14, 0.12; sigma_1 = I_ref (0.75 V + 5.6 m/s)"),
    k("wind.model.hub_height_m", IEC, NUM, "m", REQ, POS, "hub height z: Lambda_1 = 0.7 min(z, 60 m)"),
    k("wind.model.scaling", IEC, TEXT, "", "`iec_sigma`", "`iec_sigma`, `band_limited`", "`iec_sigma` scales the point turbulence to exactly sigma_1 (TurbSim's ScaleIEC); `band_limited` keeps what the finite record carries"),
    k("wind.model.rotor_effective", IEC, TEXT, "", "`spectral` (`ar1` refuses it: give `first_order` or `none` there)", "`spectral`, `first_order`, `none` (`ar1`: `first_order` or `none`)", "the rotor-averaged wind: the disk-averaged spectrum under IEC coherence, a first-order low-pass (tau = 1.2 R / V, gain 0.89), or the hub point"),
    k("wind.model.spectrum", "iec_turbulence", TEXT, "", "`kaimal`", "`kaimal`, `von_karman`", "the turbulence spectrum (L = 8.1 or 3.5 Lambda_1)"),
    k("wind.model.random_amplitudes", "iec_turbulence", BOOL, "", "false", BOOL, "false: Fourier amplitudes sqrt(2 S df) with random phases (sigma the same in every seed); true: complex Gaussian coefficients (sigma varies between seeds as in measured records)"),
    k("wind.model.order", "ar", INT, "", "50", "1 to 2000", "AR order p, fitted by Yule-Walker (Levinson-Durbin)"),
    k("wind.model.sample_period_s", "ar,ar1", NUM, "s", "1", POS, "the AR process's sample period; interpolated to the wind rate"),
    k("wind.model.path", "file", TEXT, "", REQ, "a file, or a folder of them (seed s is the s-th file in name order)", "OpenFAST `.out`/`.outb`, TurbSim `.hh`/`.bts`, CSV or wide Parquet; relative to the study file"),
    k("wind.model.drive", "file", TEXT, "", "`torque`", "`torque`, `wind`", "`torque`: the file's rotor torque drives the rotor; `wind`: the file's wind feeds the turbine's aerodynamics"),
    k("wind.model.rotor_torque_channel", "file", TEXT, "", "`RtAeroMxh`", "a channel of the file", "the rotor torque that drives the rotor"),
    k("wind.model.generator_torque_channel", "file", TEXT, "", "none", "a channel of the file", "replaces the controller's torque demand (the design's ripple is still added)"),
    k("wind.model.wind_channel", "file", TEXT, "", "none (required with `drive = \"wind\"`)", "a channel of the file", "the wind that drives the aerodynamics, or what the `wind_speed_mps` channel reports"),
    k("wind.model.generator_speed_channel", "file", TEXT, "", "none", "a channel of the file; `drive = \"torque\"`, not with `generator_torque_channel`", "the generator follows this speed through a PID instead of the baseline torque law (paper 003)"),
    k("wind.model.speed_tracking.kp_nms_per_rad", "file", NUM, "N m s/rad", "1.84e4 (nrel5mw; without `turbine.reference` the table must be given where `generator_speed_channel` is)", NONNEG, "the speed PID's proportional gain"),
    k("wind.model.speed_tracking.ki_nm_per_rad", "file", NUM, "N m/rad", "4.1e4 (nrel5mw)", NONNEG, "its integral gain"),
    k("wind.model.speed_tracking.kd_nms2_per_rad", "file", NUM, "N m s^2/rad", "0 (nrel5mw)", NONNEG, "its derivative gain"),
    k("wind.model.speed_tracking.filter_corner_hz", "file", NUM, "Hz", "10 (nrel5mw)", POS, "low-pass of the generator speed it tracks"),
    k("wind.model.start_s", "file", NUM, "s", "0", NONNEG, "time in the file at which the run starts"),
    k("wind.model.hub_loads.frame", "file", TEXT, "", "`nonrotating`", "`nonrotating`, `rotating`", "the frame of the shear forces and bending moments: OpenFAST's nonrotating shaft frame `s` (LSShftFys, LSSTipMys) or its rotating frame `a` (LSShftFya, LSSGagMya), turned into `s` by the azimuth at the file's own samples"),
    k("wind.model.hub_loads.thrust_channel", "file", TEXT, "", "none", "a channel of the file in N, kN or MN; with `rotor_support.thrust = false`", "the rotor's thrust along the shaft (OpenFAST's RotThrust or LSShftFxa); channel `rotor_thrust_n`"),
    k("wind.model.hub_loads.shear_channels", "file", TEXTS, "", "none", "two channels of the file in N, kN or MN: y (to the left looking downwind), z (up)", "the hub's shear forces on the shaft (LSShftFys, LSShftFzs); channels `hub_force_{y,z}_n`. With shear or moment channels the file carries the rotor's weight, and the model weighs only the shaft"),
    k("wind.model.hub_loads.moment_channels", "file", TEXTS, "", "none", "two channels of the file in N m, kN m or MN m: about y, about z", "the bending moments on the shaft at `point_m` (LSSTipMys, LSSTipMzs at the tip; LSSGagMya, LSSGagMza at the strain gauge, rotating); channels `hub_moment_{y,z}_nm`"),
    k("wind.model.hub_loads.azimuth_channel", "file", TEXT, "", "none (with `frame = \"rotating\"`: this or `rotor_speed_channel`)", "a channel of the file in deg or rad", "the rotor's azimuth (OpenFAST's Azimuth or LSSTipPxa)"),
    k("wind.model.hub_loads.rotor_speed_channel", "file", TEXT, "", "none", "a channel of the file in rpm or rad/s; `frame = \"rotating\"` without `azimuth_channel`", "where the file has no azimuth: the rotor's speed (OpenFAST's RotSpeed), integrated by the trapezoidal rule at the file's samples from `initial_azimuth_deg`"),
    k("wind.model.hub_loads.initial_azimuth_deg", "file", NUM, "deg", "0", "-360 to 360", "the azimuth at the file's first sample with `rotor_speed_channel`: ElastoDyn's initial Azimuth"),
    k("wind.model.hub_loads.azimuth_offset_deg", "file", NUM, "deg", "0", "-360 to 360", "ElastoDyn's AzimB1Up: its Azimuth output is the rotating frame's angle plus this"),
    k("wind.model.hub_loads.point_m", "file", NUM, "m", "0", "a number", "where the file's forces act and its moments are taken, downwind of the hub along the shaft: 0 at the shaft tip (LSSTip), ElastoDyn's ShftGagL at the gauge (LSSGag)"),
    // [designs.NAME]
    k("designs.NAME.ripple[].order", "", INT, "", REQ, "1 to 96; at most 8 distinct orders over all designs", "order o_j of the electrical angle"),
    k("designs.NAME.ripple[].amplitude_nm", "", NUM, "N m", REQ, "any (a negative amplitude is the phase turned by 180 deg)", "amplitude A_j on the generator shaft"),
    k("designs.NAME.ripple[].phase_deg", "", NUM, "deg", "0", "any", "phase phi_j"),
    k("designs.NAME.ripple_scaling", "", TEXT, "", "`torque`", "`torque`, `absolute`", "`torque`: s = T_ctrl / `reference_torque_nm`, the amplitudes given at that torque; `absolute`: s = 1"),
    k("designs.NAME.reference_torque_nm", "", NUM, "N m", "43093.55 (nrel5mw: its rated HSS torque; otherwise required for a torque-scaled design with ripple)", POS, "the torque the amplitudes are given at"),
    // [variants.NAME]
    k("variants.NAME", "", "table", "", "{} (the base study)", "any key of the study", "a partial study merged over the base (tables merge key by key, values replace); a table over a list of named tables patches the elements it names (`[variants.W.drivetrain.stages.hss]`)"),
    // [matrix]
    k("matrix.wind_speeds_mps", "", NUMS, "m/s", "[] (then `wind_bins`)", "values > 0 and at most 70; not with `wind_bins`", "mean wind speeds"),
    k("matrix.wind_bins.cut_in_mps", "", NUM, "m/s", "no bins", POS, "bins of equal width from cut-in to cut-out, whose centres replace `wind_speeds_mps`, each weighted by its probability under `[site]`"),
    k("matrix.wind_bins.cut_out_mps", "", NUM, "m/s", REQ, "> `cut_in_mps`, at most 70", "the bins' upper end"),
    k("matrix.wind_bins.width_mps", "", NUM, "m/s", REQ, "> 0, dividing cut_out_mps - cut_in_mps", "the bins' width"),
    k("matrix.turbulence_intensities", "", NUMS, "1", "[] (no such axis)", "fractions in (0, 1), ascending; an `iec_turbulence`, `ar` or `ar1` wind model", "every wind speed runs at each intensity (sigma_1 = TI V), weighted over a lifetime by its bin's probability given V under IEC 61400-1's log-normal sigma_1 (each value stands for the bin between the midpoints to its neighbours)"),
    k("matrix.seeds", "", "integer or list of integers", "", REQ, "a count n >= 1 (seeds 1..n), or the seed numbers", "the wind realisations; designs and variants of one seed share its wind"),
    k("matrix.designs", "", TEXTS, "", REQ, "names of `[designs.NAME]`", "the designs to run"),
    k("matrix.variants", "", TEXTS, "", REQ, "names of `[variants.NAME]`", "the variants to run"),
    k("matrix.faults", "", TEXTS, "", "[\"none\"]", "`none` and names of `[faults.NAME]`", "the fault axis"),
    k("matrix.baseline_design", "", TEXT, "", "the first design", "one of `designs`", "the design changes are reported against"),
    k("matrix.target_ci_pct", "", NUM, "%", "none (run `seeds`)", "> 0; `seeds` a count of at least 3", "adds a seed at a time until every headline change's paired 95 % interval spans less than this many percentage points (`--target-ci`)"),
    k("matrix.max_seeds", "", INT, "", "4 x `seeds`", ">= `seeds`", "the most seeds `target_ci_pct` may run (`--max-seeds`)"),
    // [site]
    k("site.distribution.kind", "rayleigh,weibull,iec_class", TEXT, "", "without `[site]`: the IEC wind model's class", "`rayleigh`, `weibull`, `iec_class`", "P(V < v) = 1 - exp(-pi (v / 2 V_ave)^2), 1 - exp(-(v / C)^k), or Rayleigh with V_ave = 0.2 V_ref; a bin's probability is P(v + w/2) - P(v - w/2)"),
    k("site.distribution.mean_mps", "rayleigh", NUM, "m/s", REQ, POS, "V_ave"),
    k("site.distribution.scale_mps", "weibull", NUM, "m/s", REQ, POS, "C"),
    k("site.distribution.shape", "weibull", NUM, "1", REQ, POS, "k"),
    k("site.distribution.turbine_class", "iec_class", TEXT, "", REQ, "`I`, `II`, `III`", "V_ave 10, 8.5, 7.5 m/s"),
    // [faults.NAME]
    k("faults.NAME.kind", "voltage_dip,disconnection,emergency_stop,start_up", TEXT, "", REQ, "`voltage_dip`, `disconnection`, `emergency_stop`, `start_up`", "a symmetric grid voltage dip (needs the DFIG); the generator torque dropping to zero; a disconnection with pitch to feather and the brake (needs `drivetrain.brake.torque_nm`); a start from idle"),
    k("faults.NAME.start_s", "voltage_dip", NUM, "s", REQ, "0 to `study.duration_s`", "the dip's start"),
    k("faults.NAME.duration_s", "voltage_dip", NUM, "s", REQ, POS, "its duration"),
    k("faults.NAME.duration_jitter_s", "voltage_dip", NUM, "s", "0", "0 to `duration_s`", "the duration is drawn per wind realisation uniformly within +- this"),
    k("faults.NAME.remaining_voltage", "voltage_dip", NUM, "1", REQ, "0 to 1", "the voltage during the dip as a fraction of nominal"),
    k("faults.NAME.at_s", "disconnection", NUM, "s", REQ, "0 to `study.duration_s`", "when the torque drops"),
    k("faults.NAME.disconnect_s", "emergency_stop", NUM, "s", REQ, "0 to `study.duration_s`", "the disconnection"),
    k("faults.NAME.brake_start_s", "emergency_stop", NUM, "s", REQ, "`disconnect_s` to `study.duration_s`", "the blades pitch to feather and the brake ramps in from here"),
    k("faults.NAME.brake_full_s", "emergency_stop", NUM, "s", REQ, "`brake_start_s` to `study.duration_s` (a ramp of at least one step)", "the brake is full from here"),
    k("faults.NAME.pitch_rate_degps", "emergency_stop", NUM, "deg/s", "8", POS, "pitch rate to feather"),
    k("faults.NAME.connect_s", "start_up", NUM, "s", "none", "one of this and `connect_speed_rpm`; 0 to `study.duration_s`", "the generator connects at this time"),
    k("faults.NAME.connect_speed_rpm", "start_up", NUM, "rpm", "none", "one of this and `connect_s`; > 0", "the generator connects once it turns this fast (paper 002)"),
    k("faults.NAME.connect_ramp_s", "start_up", NUM, "s", REQ, NONNEG, "its torque ramps in over this"),
    k("faults.NAME.initial_rotor_speed_rpm", "start_up", NUM, "rpm", "3", POS, "the idle rotor speed the case starts from"),
    // [guards]
    k("guards.reverse_rotor_speed_of_rated", "", NUM, "1", "0.1", POS, "nonphysical when the rotor turns backwards faster than this fraction of its rated speed"),
    k("guards.generator_overspeed_of_rated", "", NUM, "1", "1.5", POS, "nonphysical when the generator runs above this multiple of its rated speed (trips sit at 1.1 to 1.3)"),
    k("guards.aero_torque_of_rated", "", NUM, "1", "3", POS, "nonphysical when the aerodynamic torque's magnitude exceeds this multiple of the rated rotor torque"),
    k("guards.mesh_deflection_of_backlash", "", NUM, "1", "10", POS, "nonphysical when a mesh with backlash deflects by more than this many backlashes"),
    // [ldd], [series], [run]
    k("ldd.bins", "", INT, "", "64", "1 to 4096", "load bins per component, plus an underflow and an overflow bin"),
    k("ldd.range_of_rated", "", NUMS, "1", "[-0.25, 2.0]", "2 values, ascending", "bin range as multiples of each component's static load at rated torque"),
    k("series.sample_rate_hz", "", NUM, "Hz", "1000", ">= 0; a non-zero rate's period a whole number of time steps", "rate of the block means written for `--series` cases; 0 writes every step"),
    k("series.start_s", "", NUM, "s", "the transient's end", "0 to `study.duration_s`", "the series window's start"),
    k("series.end_s", "", NUM, "s", "the duration", "0 to `study.duration_s`, after `start_s`", "the series window's end"),
    k("series.channels", "", TEXTS, "", "[] (every channel)", "channel names", "the channels written"),
    k("series.spectra", "", TEXTS, "", "[\"hss_mesh_force_n\"]", "channel names", "channels whose Welch spectra go to `spectra/` for series cases"),
    k("series.spectrum_segment_s", "", NUM, "s", "1", POS, "Welch segment length (50 % overlap, Hann window); the bin width is its inverse"),
    k("series.openfast", "", BOOL, "", "false", BOOL, "also write each series case as OpenFAST text, `openfast/<case_id>.out`"),
    k("series.openfast_binary", "", BOOL, "", "false", BOOL, "also write each series case as OpenFAST binary, `openfast/<case_id>.outb`"),
    k("run.batch_lanes", "", INT, "", "256", ">= 1", "cases integrated together on the CPU; each batch's results are written before the next starts"),
    k("run.chunk_steps", "", INT, "", "2000", ">= 1", "steps per chunk: the unit of partial reductions and progress"),
    k("run.gpu_batch_lanes", "", INT, "", "0", ">= 0", "lanes per batch on a GPU; 0 takes as many as the device and a 2 GiB host budget allow"),
    // [lifetime]
    k("lifetime.production_dlc", "", TEXT, "", "none", "any", "the design load case label of production (`\"1.2\"`), in lifetime_classes and the verdict"),
    k("lifetime.events.NAME.fault", "", TEXT, "", REQ, "a fault of `matrix.faults`, not `none`, one class per fault", "the fault whose cases represent the class"),
    k("lifetime.events.NAME.count_per_year", "", NUM, "1/year", "none", ">= 0; one of this, `count_per_life` and `hours_per_year`", "occurrences a year: N = this x `fatigue.design_life_years` over the life"),
    k("lifetime.events.NAME.count_per_life", "", NUM, "1", "none", ">= 0; one of three", "occurrences over the design life"),
    k("lifetime.events.NAME.hours_per_year", "", NUM, "h/year", "none", "0 to 8766; one of three", "hours a year in the class's condition (idling, parked): each hour counts 3600 s / T_record records"),
    k("lifetime.events.NAME.wind", "", TEXT, "", "`uniform`", "`uniform`, `site` (needs `matrix.wind_bins`)", "how the occurrences spread over the wind speeds of the class's cases: equally, or by the site's bin probabilities (each times P(TI | V) with turbulence intensities)"),
    k("lifetime.events.NAME.wind_speeds_mps", "", NUMS, "m/s", "every wind speed of the matrix", "wind speeds of the matrix", "the wind speeds whose cases of `fault` represent the class (the bins where it happens); its cases at other speeds are rated per case only"),
    k("lifetime.events.NAME.dlc", "", TEXT, "", "none", "any", "the design load case label (`\"3.1\"`)"),
    // [fatigue]
    k("fatigue.design_life_years", "", NUM, "year", "20", POS, "T_life of the lifetime weighting"),
    k("fatigue.availability", "", NUM, "1", "1", "(0, 1]", "share of T_life spent in the cases' conditions"),
    k("fatigue.equivalent_frequency_hz", "", NUM, "Hz", "1", POS, "f_eq of the DELs: N_eq = record x f_eq"),
    k("fatigue.rainflow_sample_rate_hz", "", NUM, "Hz", "every step", "> 0, at most 1 / time step", "rate of the block means the shaft channels are rainflow-counted at"),
    k("fatigue.residue", "", TEXT, "", "`half`", "`half`, `full`, `repeat`", "the rainflow residue: half cycles (ASTM E1049-85), full cycles, or the record repeated"),
    k("fatigue.sn_beyond_knee", "", TEXT, "", "`iso_reference`", "`iso_reference`, `endurance_limit`", "the gear S-N curve beyond the knee"),
    k("fatigue.shafts[].channel", "", TEXT, "", "`lss_torque_nm` and `hss_torque_nm`", "a channel", "a channel rainflow-counted per case"),
    k("fatigue.shafts[].wohler_exponent", "", NUM, "1", "4", POS, "its Wöhler exponent m"),
    k("fatigue.{gear,gears.NAME}.material", "", TEXT, "", "`case_hardened`", "`case_hardened`, `through_hardened`, `nitrided`", "ISO 6336 life-factor curves of every rated gear (`gears.NAME`: one gear, such as `hss_pinion`, overriding `gear`)"),
    k("fatigue.{gear,gears.NAME}.sigma_flim_mpa", "", NUM, "MPa", "500", POS, "root endurance limit"),
    k("fatigue.{gear,gears.NAME}.sigma_hlim_mpa", "", NUM, "MPa", "1500", POS, "flank endurance limit"),
    k("fatigue.{gear,gears.NAME}.form_factor_y_f", "", NUM, "1", "2.4", POS, "Y_F"),
    k("fatigue.{gear,gears.NAME}.stress_correction_y_s", "", NUM, "1", "1.8", POS, "Y_S"),
    k("fatigue.{gear,gears.NAME}.rim_y_b", "", NUM, "1", "1", POS, "Y_B"),
    k("fatigue.{gear,gears.NAME}.deep_tooth_y_dt", "", NUM, "1", "1", POS, "Y_DT"),
    k("fatigue.{gear,gears.NAME}.{k_f_beta,k_h_beta}", "", NUM, "1", "1.15", POS, "face load factors K_Fbeta, K_Hbeta"),
    k("fatigue.{gear,gears.NAME}.{k_f_alpha,k_h_alpha}", "", NUM, "1", "1", POS, "transverse load factors K_Falpha, K_Halpha"),
    k("fatigue.{gear,gears.NAME}.elasticity_z_e", "", NUM, "sqrt(MPa)", "189.8", POS, "Z_E (steel on steel)"),
    k("fatigue.{gear,gears.NAME}.contact_ratio_z_epsilon", "", NUM, "1", "0.9", POS, "Z_eps"),
    k("fatigue.{gear,gears.NAME}.single_contact_z_b", "", NUM, "1", "1", POS, "Z_B"),
    k("fatigue.{gear,gears.NAME}.zone_factor_z_h", "", NUM, "1", "from the angles, without profile shift", POS, "Z_H"),
    k("fatigue.{gear,gears.NAME}.flank_life_factors", "", NUM, "1", "1", POS, "Z_L Z_v Z_R Z_W Z_X"),
    k("fatigue.{gear,gears.NAME}.y_st", "", NUM, "1", "2", POS, "Y_ST"),
    k("fatigue.{gear,gears.NAME}.root_life_factors", "", NUM, "1", "1", POS, "Y_deltarelT Y_RrelT Y_X"),
    k("fatigue.bearings[].name", "", TEXT, "", "the 5 MW gearbox's HS-A/B/C and IMS-A/B/C with `turbine.reference = \"nrel5mw\"`; otherwise required (`[]` for none)", "unique", "the bearing's name; its channel is `NAME_load_n`"),
    k("fatigue.bearings[].stage", "", TEXT, "", REQ, "a parallel stage, a bending-torsional planetary stage, or `rotor_support` for a main-shaft bearing of that name", "the stage whose shaft it sits on"),
    k("fatigue.bearings[].gear", "", TEXT, "", "required on a parallel or planetary stage; none for `rotor_support`", "`pinion`, `wheel` (parallel stages); `carrier`, `planet` (bending-torsional planetary stages: the carrier's bearings, planet 1's pin bearing, no `position_m`)", "the shaft or body it sits on"),
    k("fatigue.bearings[].position_m", "", NUM, "m", "required on a parallel stage; none for a carrier, a planet or `rotor_support`", "either sign; bearings on both sides of every shaft", "along the shaft from the gear's centre plane"),
    k("fatigue.bearings[].type", "", TEXT, "", REQ, "`roller` (p = 10/3), `ball` (p = 3)", "the bearing's type"),
    k("fatigue.bearings[].dynamic_rating_n", "", NUM, "N", REQ, POS, "the basic dynamic load rating C (ISO 281)"),
    k("fatigue.bearings[].axial", "", BOOL, "", "false", BOOL, "takes a share of the helix's axial force"),
    k("fatigue.bearings[].e", "", NUM, "1", "0", NONNEG, "P = F_r while F_a / F_r <= e, else x F_r + y F_a"),
    k("fatigue.bearings[].x", "", NUM, "1", "1", NONNEG, "the radial factor"),
    k("fatigue.bearings[].y", "", NUM, "1", "0", NONNEG, "the axial factor"),
    // [rotor_support]
    k("rotor_support.rotor_mass_kg", "", NUM, "kg", REQ, POS, "blades and hub, at the hub centre"),
    k("rotor_support.rotor_diametral_inertia_kgm2", "", NUM, "kg m^2", "half of `turbine.rotor_inertia_kgm2` (a thin disc)", POS, "the rotor's inertia about a diameter through the hub"),
    k("rotor_support.shaft_mass_kg", "", NUM, "kg", "0", NONNEG, "the main shaft's mass, a uniform bar from the hub"),
    k("rotor_support.shaft_length_m", "", NUM, "m", "0", "> 0 where the shaft has mass", "the main shaft's length from the hub"),
    k("rotor_support.tilt_deg", "", NUM, "deg", "0", "-30 to 30", "the shaft's tilt, the hub raised"),
    k("rotor_support.thrust", "", BOOL, "", "true", "`false` with a decoupled torque drive", "the rotor's thrust along the shaft: Ct from the Cp/Ct/Cq file's thrust rows, or momentum theory on Cp (Heier, a Cp table)"),
    k("rotor_support.gravity_mps2", "", NUM, "m/s^2", "9.80665", NONNEG, "the acceleration of gravity"),
    k("rotor_support.mass_imbalance_kgm", "", NUM, "kg m", "0", NONNEG, "the rotor's mass imbalance m e at the hub: a force m e Omega^2 turning with the rotor (1P) on the shaft and its bearings; the GL 2010 guideline's design imbalance is an eccentricity of 0.005 R of the rotor's mass (R, unverified), 34.7e3 kg m for the NREL 5 MW"),
    k("rotor_support.aero_imbalance", "", NUM, "1", "0", "0 to 1; needs the rotor's thrust", "blade 1's thrust beyond each other blade's, as a fraction: an aerodynamic imbalance (a pitch error, a blade's own aerofoil) turning the hub's moments at 1P, amplitude T r delta / (3 + delta). The GL 2010 guideline's design case is a pitch error of 0.3 deg on one blade (R, unverified); its fraction is that pitch's relative change of the rotor's Ct"),
    k("rotor_support.wind_shear_exponent", "", NUM, "1", "0", "0 to 1; needs `hub_height_m` and the rotor's thrust", "alpha of the mean wind's power-law profile V (z / H)^alpha across the rotor: each blade's thrust share follows the dynamic pressure at its thrust centre (quasi-steady; the total stays the Ct table's), which tilts the hub's moment and adds its 3P. IEC 61400-1 ed. 3, 6.3.1.2 (normal wind profile): 0.2"),
    k("rotor_support.hub_height_m", "", NUM, "m", "none", "> the blades' thrust radius", "H in the shear's power law; the NREL 5 MW's is 90 m (Jonkman et al. 2009, table 1-1)"),
    k("rotor_support.thrust_radius_fraction", "", NUM, "1", "2/3", "0 to 1", "where each blade's thrust share acts, as a fraction of `turbine.rotor_radius_m`: 2/3 is a uniform-induction actuator disc's centre of thrust (Burton et al., Wind Energy Handbook, 3.2)"),
    k("rotor_support.bearings[].name", "", TEXT, "", REQ, "unique; letters, digits, `-_.`", "the support's name; its channels are `NAME_{normal,lateral,axial,radial}_force_n`, and `fatigue.bearings` rates it under this name"),
    k("rotor_support.bearings[].position_m", "", NUM, "m", REQ, "at least two different positions", "downwind of the hub along the shaft"),
    k("rotor_support.bearings[].radial_stiffness_npm", "", NUM, "N/m", REQ, POS, "in both radial directions"),
    k("rotor_support.bearings[].carrier", "", TEXT, "", "none (a support to ground)", "a planetary stage with `bending.carrier_mass_kg` and `bending.carrier_bearing`; not with `[platform]`", "the stage whose carrier this support is: the shaft's point joins the carrier's centre (carrier x along the shaft's lateral axis, y along its normal) through the radial stiffness, so the rotor's weight and thrust moments reach the carrier's and planets' bearings (the GRC load path)"),
    k("rotor_support.bearings[].axial_stiffness_npm", "", NUM, "N/m", "0", "> 0 on at least one support", "0: a floating bearing or a torque arm"),
    k("rotor_support.bearings[].radial_damping_nspm", "", NUM, "N s/m", "from `damping_ratio`", NONNEG, "radial damping"),
    k("rotor_support.bearings[].axial_damping_nspm", "", NUM, "N s/m", "from `damping_ratio`", NONNEG, "axial damping"),
    k("rotor_support.bearings[].damping_ratio", "", NUM, "1", "0.02", "0 to 1", "c = 2 zeta sqrt(k m) on the rotor and shaft's mass, where no damping is given"),
    // [platform]
    k("platform.mass_kg", "", NUM, "kg", REQ, POS, "platform, tower and nacelle: everything but the rotor and its shaft"),
    k("platform.inertia_kgm2", "", NUMS, "kg m^2", REQ, "3 values > 0", "roll, pitch, yaw, about the centre of mass"),
    k("platform.added_mass_kg", "", NUMS, "kg", "[0, 0, 0]", "3 values >= 0", "the fluid's added mass in surge, sway, heave"),
    k("platform.added_inertia_kgm2", "", NUMS, "kg m^2", "[0, 0, 0]", "3 values >= 0", "the fluid's added inertia in roll, pitch, yaw"),
    k("platform.heave_stiffness_npm", "", NUM, "N/m", REQ, POS, "hydrostatic heave stiffness"),
    k("platform.rotation_stiffness_nm_per_rad", "", NUMS, "N m/rad", REQ, "3 values > 0", "roll, pitch, yaw restoring (hydrostatics and mooring)"),
    k("platform.translation_damping_ns_per_m", "", NUMS, "N s/m", "[0, 0, 0]", "3 values >= 0", "linear damping in surge, sway, heave"),
    k("platform.rotation_damping_nms_per_rad", "", NUMS, "N m s/rad", "[0, 0, 0]", "3 values >= 0", "linear damping in roll, pitch, yaw"),
    k("platform.mooring_displacement_m", "", NUMS, "m", REQ, "2 to 9 values, ascending", "the mooring table's horizontal displacements, in surge and in sway alike"),
    k("platform.mooring_force_n", "", NUMS, "N", REQ, "one per displacement, rising through 0 m", "the mooring lines' restoring force at each displacement, interpolated linearly"),
    k("platform.hub_downwind_m", "", NUM, "m", REQ, "any", "the hub centre downwind of the platform's centre of mass (negative: upwind)"),
    k("platform.hub_height_m", "", NUM, "m", REQ, "any", "the hub centre above the platform's centre of mass"),
    // [uncertain."KEY"]
    k("uncertain.NAME.distribution", "uniform,normal,log_normal,values", TEXT, "", REQ, "`uniform`, `normal`, `log_normal`, `values`", "what the key's value is drawn from, once per seed (its own stream, from the study seed, the key and the seed): every design and variant of the seed runs with that value"),
    k("uncertain.NAME.low", "uniform", NUM, "the key's", REQ, "finite, < `high`", "the range's low end"),
    k("uncertain.NAME.high", "uniform", NUM, "the key's", REQ, "finite, > `low`", "the range's high end"),
    k("uncertain.NAME.mean", "normal", NUM, "the key's", REQ, "finite, within the bounds", "the mean"),
    k("uncertain.NAME.std", "normal", NUM, "the key's", REQ, POS, "the standard deviation (before truncation)"),
    k("uncertain.NAME.median", "log_normal", NUM, "the key's", REQ, "> 0, within the bounds", "exp of ln X's mean"),
    k("uncertain.NAME.sigma_ln", "log_normal", NUM, "1", REQ, POS, "the standard deviation of ln X"),
    k("uncertain.NAME.low", "normal,log_normal", NUM, "the key's", "none (the verdict's low end: 2 standard deviations below the centre)", "< `high`, at least 0.1 standard deviations below it (> 0 for `log_normal`)", "truncation: no draw below it"),
    k("uncertain.NAME.high", "normal,log_normal", NUM, "the key's", "none (the verdict's high end: 2 standard deviations above the centre)", "> `low`", "truncation: no draw above it"),
    k("uncertain.NAME.values", "values", NUMS, "the key's", REQ, "at least two distinct finite values", "one of them, each as likely"),
];

/// Expands `{a,b}` alternatives (and the `{BENDING_BEARINGS}` placeholder) into every path.
pub fn expand(path: &str) -> Vec<String> {
    let path = path.replace("{BENDING_BEARINGS}", BENDING_BEARINGS);
    let Some(open) = path.find('{') else {
        return vec![path];
    };
    let close = open + path[open..].find('}').expect("a closed alternative");
    path[open + 1..close]
        .split(',')
        .flat_map(|alt| expand(&format!("{}{alt}{}", &path[..open], &path[close + 1..])))
        .collect()
}

/// The support a bending stage's bearing carries and the stage kind it belongs to.
const BEARING_KINDS: &[(&str, &str)] = &[
    ("pinion_bearing", "parallel"),
    ("wheel_bearing", "parallel"),
    ("sun_bearing", "planetary"),
    ("planet_bearing", "planetary"),
    ("carrier_bearing", "planetary"),
];

/// Every (path, tag value) pair the declarations name, one per alternative and per value of
/// `when` ("" where the key exists always): what the schema must accept.
pub fn declared() -> Vec<(String, String)> {
    let mut pairs = Vec::new();
    for k in KEYS {
        for path in expand(k.path) {
            let bearing_kind = BEARING_KINDS
                .iter()
                .find(|(b, _)| path.contains(&format!(".{b}.")))
                .map(|(_, kind)| *kind);
            if k.when.is_empty() {
                pairs.push((path.clone(), String::new()));
            }
            for w in k.when.split(',').filter(|w| !w.is_empty()) {
                if bearing_kind.is_none_or(|kind| kind == w) {
                    pairs.push((path.clone(), w.to_string()));
                }
            }
        }
    }
    pairs
}

/// The declaration of a key as validation names it (`drivetrain.stages[2].teeth_sun`,
/// `designs.LC1.ripple[0].order`), if there is one.
pub fn find(key: &str) -> Option<&'static Key> {
    let parts: Vec<&str> = key.split('.').collect();
    KEYS.iter().find(|k| {
        expand(k.path).iter().any(|p| {
            let want: Vec<&str> = p.split('.').collect();
            want.len() == parts.len()
                && want.iter().zip(&parts).all(|(w, g)| {
                    let g = strip_index(g);
                    *w == "NAME" || *w == g || w.strip_suffix("[]") == Some(g)
                })
        })
    })
}

fn strip_index(s: &str) -> &str {
    s.split('[').next().unwrap_or(s)
}

impl Key {
    /// What a message says is allowed: the values and the unit.
    pub fn allowed_text(&self) -> String {
        match self.unit {
            "" | "1" => self.allowed.to_string(),
            u => format!("{} ({u})", self.allowed),
        }
    }
}

/// docs/reference.md: every key, section by section.
pub fn reference_markdown() -> String {
    use std::fmt::Write;
    let mut s = String::from(
        "# Study file reference\n\n<!-- Generated by `drivelanes scenarios --reference` from src/scenario/keys.rs; tests/schema_reference.rs checks that it is current. Do not edit by hand. -->\n\nEvery key a study file (TOML) accepts. A path is dotted: `[]` is an element of a list of tables (`[[drivetrain.stages]]`), `NAME` a name the study chooses (`[designs.LC1]`), and keys marked *when kind = ...* exist only in a table of that `kind` (`model` for `turbine.aero`, `distribution` for `uncertain`). Units are SI unless the column says otherwise; `required` keys have no default. Unknown keys are refused with the allowed ones, so a misspelt key is never ignored. The shipped studies (`drivelanes scenarios`) show every section in use; scenarios/README.md describes them and the models behind the keys.\n",
    );
    for (section, about) in SECTIONS {
        let _ = write!(s, "\n## `[{section}]`\n\n{about}\n\n| key | type | unit | default | allowed | meaning |\n|---|---|---|---|---|---|\n");
        for key in KEYS.iter().filter(|k| {
            k.path.split(['.', '{']).next() == Some(*section)
                || (k.path.starts_with("{BENDING_BEARINGS}") && *section == "drivetrain")
        }) {
            let path = key.path.replace("{BENDING_BEARINGS}", BENDING_BEARINGS);
            let name = match key.when {
                "" => format!("`{path}`"),
                _ if key.path.starts_with("{BENDING_BEARINGS}") => format!(
                    "`{path}` *pinion and wheel bearings when kind = parallel, sun, planet and carrier bearings when kind = planetary*"
                ),
                w => format!("`{path}` *when kind = {}*", w.replace(',', ", ")),
            };
            let cell = |t: &str| {
                if t.is_empty() {
                    "–".to_string()
                } else {
                    t.replace('|', "\\|")
                }
            };
            let _ = writeln!(
                s,
                "| {name} | {} | {} | {} | {} | {} |",
                cell(key.kind),
                cell(key.unit),
                cell(key.default),
                cell(key.allowed),
                cell(key.about)
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alternatives_expand_and_validation_paths_find_their_key() {
        assert_eq!(
            expand("fatigue.{gear,gears.NAME}.y_st"),
            vec!["fatigue.gear.y_st", "fatigue.gears.NAME.y_st"]
        );
        assert_eq!(expand("{BENDING_BEARINGS}.ball.balls").len(), 5);
        assert_eq!(find("drivetrain.stages[2].teeth_sun").unwrap().unit, "");
        assert_eq!(
            find("designs.LC1.ripple[0].amplitude_nm").unwrap().unit,
            "N m"
        );
        assert_eq!(find("fatigue.gears.hss_pinion.y_st").unwrap().default, "2");
        assert!(find("study.nonsense").is_none());
    }

    #[test]
    fn every_section_has_keys_and_every_key_a_section() {
        for k in KEYS {
            let top = expand(k.path)[0].split('.').next().unwrap().to_string();
            assert!(SECTIONS.iter().any(|(s, _)| *s == top), "{}", k.path);
        }
        for (s, _) in SECTIONS {
            assert!(reference_markdown().contains(&format!("| `{s}.")), "{s}");
        }
    }
}
