//! Writing a world as a .vxa text that the paper's engine runs, VoxCAD opens and
//! [`super::import_vxa`] reads back exactly.
//!
//! The paper's engine (VoxCAD-era Voxelyze, `voxelyze -f FILE.vxa`) reads some sections without
//! checking that they are there, and crashes on a file that leaves them out (issue 18). So the
//! document has every element of the authors' `base_controller.vxa`, in its order.

use std::fmt::Write;

use quick_xml::escape::escape;

use super::{VxaError, VxaSettings, PALETTE_GAP_NAME};
use crate::morphology::{Material, Morphology};

/// `Simulator/GA/FitnessFileName`: the result file the paper's engine writes, in the directory
/// it runs in (its `-of FILE` option overrides it). It holds the trace of the last voxel, from
/// which the paper's fitness is `TraceZ[last] - TraceZ[0]`.
pub const ENGINE_FITNESS_FILE: &str = "fitness.xml";

/// The largest material id ASCII_READABLE data can hold as a digit.
const MAX_WRITABLE_ID: u8 = 9;

/// The display colour (red, green, blue) of a palette placeholder: grey.
const GAP_COLOUR: [f64; 3] = [0.5, 0.5, 0.5];

/// The palette entry written for an id the morphology does not define (see
/// [`PALETTE_GAP_NAME`]): the paper's passive material under the placeholder name. No voxel
/// uses it.
fn gap_material() -> Material {
    Material {
        name: PALETTE_GAP_NAME.to_owned(),
        ..Material::paper_passive()
    }
}

/// Display colours (red, green, blue) by material id, so materials look distinct in VoxCAD:
/// passive cyan and contractile red, as in base_controller.vxa.
fn colour(id: u8, cte: f64) -> [f64; 3] {
    match (id, cte) {
        (1, _) => [0.0, 1.0, 1.0],
        (_, c) if c > 0.0 => [1.0, 0.0, 0.0],
        (_, c) if c < 0.0 => [0.0, 1.0, 0.0],
        _ => [0.0, 0.0, 1.0],
    }
}

/// Writes `morphology` (validated first), its optional phase offsets (one per lattice cell, z, y,
/// x order, validated too) and `settings` as a .vxa document.
///
/// The document runs in the paper's engine (`voxelyze -f FILE`, which writes
/// [`ENGINE_FITNESS_FILE`]) and opens in VoxCAD: it has every element of the authors'
/// `base_controller.vxa`, and the palette lists ids 1 to the largest, with a placeholder
/// ([`PALETTE_GAP_NAME`]) for each id the morphology does not define. Without phase offsets
/// (no `<PhaseOffset>` section) the engine actuates every voxel with phase 0.
///
/// Numbers are written in Rust's shortest round-trip form, so importing the text gives the same
/// bits (the engine parses them with `atof`, to the same doubles). Material ids must be 1-9
/// (ASCII_READABLE digits).
pub fn export_vxa(
    morphology: &Morphology,
    phase_offsets: Option<&[f64]>,
    settings: &VxaSettings,
) -> Result<String, VxaError> {
    morphology.validate()?;
    if let Some(offsets) = phase_offsets {
        morphology.validate_phase_offsets(offsets)?;
    }
    if let Some(&id) = morphology.palette.keys().find(|&&id| id > MAX_WRITABLE_ID) {
        return Err(VxaError::UnwritableMaterialId(id));
    }
    let mut out = String::with_capacity(16_384 + morphology.cell_count() * 24);
    write_document(&mut out, morphology, phase_offsets, settings)
        .expect("writing to a String cannot fail");
    Ok(out)
}

/// `f64` in its shortest round-trip spelling.
fn num(v: f64) -> String {
    format!("{v:?}")
}

fn flag(on: bool) -> &'static str {
    if on {
        "1"
    } else {
        "0"
    }
}

/// Writes the document in the element order of the authors' `base_controller.vxa`, with every
/// element that file has, so that the paper's engine (which reads some sections without checking
/// that they are there) and VoxCAD find all of them. Elements of features the model does not
/// have are written with the value that turns the feature off, and the parameters of those
/// features with the template's values (the engine reads them only when the feature is on).
fn write_document(
    out: &mut String,
    m: &Morphology,
    phase_offsets: Option<&[f64]>,
    s: &VxaSettings,
) -> std::fmt::Result {
    writeln!(out, "<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>")?;
    writeln!(out, "<VXA Version=\"1.0\">")?;
    write_simulator(out, s)?;
    write_environment(out, m, s)?;
    write_vxc(out, m, phase_offsets)?;
    writeln!(out, "</VXA>")
}

fn write_simulator(out: &mut String, s: &VxaSettings) -> std::fmt::Result {
    writeln!(
        out,
        "  <Simulator>
    <Integration>
      <Integrator>0</Integrator>
      <DtFrac>{dt_frac}</DtFrac>
    </Integration>
    <Damping>
      <BondDampingZ>{bond}</BondDampingZ>
      <ColDampingZ>{col}</ColDampingZ>
      <SlowDampingZ>{slow}</SlowDampingZ>
    </Damping>
    <Collisions>
      <SelfColEnabled>{self_col}</SelfColEnabled>
      <ColSystem>3</ColSystem>
      <CollisionHorizon>{horizon}</CollisionHorizon>
    </Collisions>
    <Features>
      <MaxVelLimitEnabled>0</MaxVelLimitEnabled>
      <BlendingEnabled>0</BlendingEnabled>
      <FluidDampEnabled>0</FluidDampEnabled>
      <VolumeEffectsEnabled>0</VolumeEffectsEnabled>
      <PoissonKickBackEnabled>0</PoissonKickBackEnabled>
      <EnforceLatticeEnabled>0</EnforceLatticeEnabled>
    </Features>
    <SurfMesh>
      <CMesh>
        <DrawSmooth>1</DrawSmooth>
        <Vertices/>
        <Facets/>
        <Lines/>
      </CMesh>
    </SurfMesh>
    <StopCondition>
      <StopConditionType>2</StopConditionType>
      <StopConditionValue>{stop}</StopConditionValue>
      <InitCmTime>{init_cm}</InitCmTime>
      <ActuationStartTime>{actuation_start}</ActuationStartTime>
    </StopCondition>
    <EquilibriumMode>
      <EquilibriumModeEnabled>0</EquilibriumModeEnabled>
    </EquilibriumMode>
    <GA>
      <WriteFitnessFile>1</WriteFitnessFile>
      <FitnessFileName>{fitness_file}</FitnessFileName>
    </GA>
    <MinTempFact>{min_temp_fact}</MinTempFact>
    <MaxTempFactChange>1e-05</MaxTempFactChange>
    <DampEvolvedStiffness>1</DampEvolvedStiffness>
    <MaxStiffnessChange>10000</MaxStiffnessChange>
    <MinElasticMod>5000000.0</MinElasticMod>
    <MaxElasticMod>500000000.0</MaxElasticMod>
    <ErrorThreshold>0</ErrorThreshold>
    <ThresholdTime>0</ThresholdTime>
    <MaxKP>0</MaxKP>
    <MaxKI>0</MaxKI>
    <MaxANTIWINDUP>0</MaxANTIWINDUP>
  </Simulator>",
        dt_frac = num(s.dt_frac),
        bond = num(s.bond_damping_z),
        col = num(s.col_damping_z),
        slow = num(s.slow_damping_z),
        self_col = flag(s.self_collisions),
        horizon = num(s.collision_horizon),
        stop = num(s.stop_time_s),
        init_cm = num(s.init_cm_time_s),
        actuation_start = num(s.actuation_start_s),
        fitness_file = ENGINE_FITNESS_FILE,
        min_temp_fact = num(s.min_temp_fact),
    )
}

fn write_environment(out: &mut String, m: &Morphology, s: &VxaSettings) -> std::fmt::Result {
    writeln!(
        out,
        "  <Environment>\n    <Boundary_Conditions>\n      <NumBCs>{}</NumBCs>",
        m.boundary.len()
    )?;
    for region in &m.boundary {
        let [x, y, z] = region.corner.map(num);
        let [dx, dy, dz] = region.size.map(num);
        let [fx, fy, fz] = region.force_n.map(num);
        let [tx, ty, tz] = region.torque_nm.map(num);
        writeln!(
            out,
            "      <FRegion>
        <PrimType>0</PrimType>
        <X>{x}</X>
        <Y>{y}</Y>
        <Z>{z}</Z>
        <dX>{dx}</dX>
        <dY>{dy}</dY>
        <dZ>{dz}</dZ>
        <Radius>0</Radius>
        <R>0.4</R>
        <G>0.6</G>
        <B>0.4</B>
        <alpha>1</alpha>
        <DofFixed>{dof}</DofFixed>
        <ForceX>{fx}</ForceX>
        <ForceY>{fy}</ForceY>
        <ForceZ>{fz}</ForceZ>
        <TorqueX>{tx}</TorqueX>
        <TorqueY>{ty}</TorqueY>
        <TorqueZ>{tz}</TorqueZ>
        <DisplaceX>0</DisplaceX>
        <DisplaceY>0</DisplaceY>
        <DisplaceZ>0</DisplaceZ>
        <AngDisplaceX>0</AngDisplaceX>
        <AngDisplaceY>0</AngDisplaceY>
        <AngDisplaceZ>0</AngDisplaceZ>
      </FRegion>",
            dof = region.dof_fixed,
        )?;
    }
    writeln!(
        out,
        "    </Boundary_Conditions>
    <Gravity>
      <GravEnabled>{grav}</GravEnabled>
      <GravAcc>{grav_acc}</GravAcc>
      <FloorEnabled>0</FloorEnabled>
      <FloorSlope>0.0</FloorSlope>
    </Gravity>
    <Thermal>
      <TempEnabled>1</TempEnabled>
      <TempAmp>{temp_amp}</TempAmp>
      <TempBase>{temp_base}</TempBase>
      <VaryTempEnabled>1</VaryTempEnabled>
      <TempPeriod>{temp_period}</TempPeriod>
    </Thermal>
    <LightSource>
      <X>0</X>
      <Y>0</Y>
      <Z>0</Z>
    </LightSource>
    <RegenerationModel>
      <TiltVectorsUpdatesPerTempCycle>0</TiltVectorsUpdatesPerTempCycle>
      <RegenerationModelUpdatesPerTempCycle>0</RegenerationModelUpdatesPerTempCycle>
      <NumHiddenRegenerationNeurons>0</NumHiddenRegenerationNeurons>
      <RegenerationModelInputBias>1</RegenerationModelInputBias>
    </RegenerationModel>
    <ForwardModel>
      <ForwardModelUpdatesPerTempCycle>0</ForwardModelUpdatesPerTempCycle>
    </ForwardModel>
    <Controller>
      <ControllerUpdatesPerTempCycle>0</ControllerUpdatesPerTempCycle>
    </Controller>
    <Signaling>
      <SignalingUpdatesPerTempCycle>0</SignalingUpdatesPerTempCycle>
      <DepolarizationsPerTempCycle>5</DepolarizationsPerTempCycle>
      <RepolarizationsPerTempCycle>1</RepolarizationsPerTempCycle>
    </Signaling>
    <GrowthAmplitude>0</GrowthAmplitude>
    <GrowthSpeedLimit>0</GrowthSpeedLimit>
    <GreedyGrowth>0</GreedyGrowth>
    <GreedyThreshold>0</GreedyThreshold>
    <TimeBetweenTraces>{traces}</TimeBetweenTraces>
    <SavePassiveData>0</SavePassiveData>
    <StickyFloor>0</StickyFloor>
    <BlockPushing>0</BlockPushing>
    <BlockMaterial>8</BlockMaterial>
    <ContractOnly>0</ContractOnly>
    <ExpandOnly>0</ExpandOnly>
    <FallingProhibited>0</FallingProhibited>
    <FluidEnvironment>0</FluidEnvironment>
    <AggregateDragCoefficient>750</AggregateDragCoefficient>
  </Environment>",
        grav = flag(s.gravity),
        grav_acc = num(s.grav_acc_m_s2),
        temp_amp = num(s.temp_amp),
        temp_base = num(s.temp_base),
        temp_period = num(s.temp_period_s),
        traces = num(s.time_between_traces_s),
    )
}

fn write_vxc(out: &mut String, m: &Morphology, phase_offsets: Option<&[f64]>) -> std::fmt::Result {
    writeln!(
        out,
        "  <VXC Version=\"0.93\">
    <Lattice>
      <Lattice_Dim>{dim}</Lattice_Dim>
      <X_Dim_Adj>1</X_Dim_Adj>
      <Y_Dim_Adj>1</Y_Dim_Adj>
      <Z_Dim_Adj>1</Z_Dim_Adj>
      <X_Line_Offset>0</X_Line_Offset>
      <Y_Line_Offset>0</Y_Line_Offset>
      <X_Layer_Offset>0</X_Layer_Offset>
      <Y_Layer_Offset>0</Y_Layer_Offset>
    </Lattice>
    <Voxel>
      <Vox_Name>BOX</Vox_Name>
      <X_Squeeze>1</X_Squeeze>
      <Y_Squeeze>1</Y_Squeeze>
      <Z_Squeeze>1</Z_Squeeze>
    </Voxel>
    <Palette>",
        dim = num(m.voxel_size_m),
    )?;
    // The engine and VoxCAD take the n-th <Material> as material n (the ID attribute is not
    // read), so every id from 1 to the largest is written, a gap as a placeholder.
    let gap = gap_material();
    let largest = m.palette.keys().next_back().copied().unwrap_or(0);
    for id in 1..=largest {
        let material = m.palette.get(&id).unwrap_or(&gap);
        let [r, g, b] = if m.palette.contains_key(&id) {
            colour(id, material.cte_per_k)
        } else {
            GAP_COLOUR
        };
        writeln!(
            out,
            "      <Material ID=\"{id}\">
        <MatType>0</MatType>
        <Name>{name}</Name>
        <Display>
          <Red>{r}</Red>
          <Green>{g}</Green>
          <Blue>{b}</Blue>
          <Alpha>1</Alpha>
        </Display>
        <Mechanical>
          <MatModel>0</MatModel>
          <Elastic_Mod>{e}</Elastic_Mod>
          <Plastic_Mod>0</Plastic_Mod>
          <Yield_Stress>0</Yield_Stress>
          <FailModel>0</FailModel>
          <Fail_Stress>0</Fail_Stress>
          <Fail_Strain>0</Fail_Strain>
          <Density>{rho}</Density>
          <Poissons_Ratio>{nu}</Poissons_Ratio>
          <CTE>{cte}</CTE>
          <uStatic>{mu_s}</uStatic>
          <uDynamic>{mu_d}</uDynamic>
        </Mechanical>
      </Material>",
            name = escape(material.name.as_str()),
            e = num(material.youngs_modulus_pa),
            rho = num(material.density_kg_m3),
            nu = num(material.poisson_ratio),
            cte = num(material.cte_per_k),
            mu_s = num(material.static_friction),
            mu_d = num(material.dynamic_friction),
        )?;
    }
    let [nx, ny, nz] = m.dims;
    writeln!(
        out,
        "    </Palette>
    <Structure Compression=\"ASCII_READABLE\">
      <X_Voxels>{nx}</X_Voxels>
      <Y_Voxels>{ny}</Y_Voxels>
      <Z_Voxels>{nz}</Z_Voxels>
      <numRegenerationModelSynapses>0</numRegenerationModelSynapses>
      <numForwardModelSynapses>0</numForwardModelSynapses>
      <numControllerSynapses>0</numControllerSynapses>
      <Data>"
    )?;
    let layer_len = nx * ny;
    for layer in m.cells.chunks(layer_len) {
        let digits: String = layer.iter().map(|&id| char::from(b'0' + id)).collect();
        writeln!(out, "        <Layer><![CDATA[{digits}]]></Layer>")?;
    }
    writeln!(out, "      </Data>")?;
    if let Some(offsets) = phase_offsets {
        writeln!(out, "      <PhaseOffset>")?;
        for layer in offsets.chunks(layer_len) {
            let values: Vec<String> = layer.iter().map(|&v| num(v)).collect();
            writeln!(
                out,
                "        <Layer><![CDATA[{}]]></Layer>",
                values.join(", ")
            )?;
        }
        writeln!(out, "      </PhaseOffset>")?;
    }
    writeln!(out, "    </Structure>\n  </VXC>")
}
