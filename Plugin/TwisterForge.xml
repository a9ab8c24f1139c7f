<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="Tornado" class="vtkTornadoSource" label="Tornado">
      <Documentation
        short_help="A sketched tornado: a self-advecting vortex-filament core."
        long_help="TwisterForge tornado (Chen, Gain, Chomaz, Cani, MIG 2024).">
        The Tornado source animates a tornado from a few curves. Its core is a vortex
        filament (a polyline) that moves by the velocity it induces on itself: the
        regularized Biot–Savart law of its segments, a local induction term, the image
        filament below the ground that keeps the flow from entering it, and the wind.
        The core's base stays on the ground; its top is tethered to the parent storm
        (moves with the wind) or free. Output port 0 (Core) is the filament with point
        arrays Velocity, Curvature, Tangent, Normal, Binormal, ArcLength and field data
        Circulation, CoreRadius, Time. Port 1 (Particles) holds the dust advected through the
        funnel flow (Velocity, Speed, StreamFunction, ParticleId, Age, RadialDistance, ArcLength; use
        Temporal Particles To Pathlines on it for trails), port 2 (Funnel) the funnel surface,
        the profile swept around the curved core (StreamFunction, Velocity, ArcLength), port 3
        (Glyphs) velocity samples around the core for the Glyph filter, port 4 (Profile) a
        table of the profile keyframes and the current profile (columns ArcLength, Radius keyframe i (t = … s), Radius) for a Line Chart View, port 5
        (Terrain) the ground surface with point arrays Elevation and Normals. An optional
        Terrain input (a 2D image with an elevation array, e.g. a DEM read with the GDAL
        Raster Reader, or a point set / surface of (x, y, z) samples) with Terrain Type
        heightfield makes the ground a triangulated height field: the core's base follows its
        surface and the particles never go below it.
        Port 6 (Debris) holds the pieces with inertia the tornado picks up from the ground
        (Velocity, Speed, Mass, Size, DebrisId, Age), port 7 (Solids) the rigid pieces (a
        house of planks, or the pieces connected to the Solids input) where they are now, with
        PieceId, Velocity and Broken (1 once a joint of the piece has snapped); both are
        one-way coupled: the tornado moves them, they do not change the flow.
        The source is time dependent: frame k is at
        t = k × Frame Interval; playing forward continues the run, going back restarts it
        from the latest checkpoint before that frame (kept every 10 frames, memory bounded),
        and any frame is the same bit for bit however it was reached; a property change
        rebuilds the run. Long updates report progress and stop on Abort.
        A Scene File (JSON, version 1), when given, defines the whole tornado and the
        properties below are not used; the same file runs on the command line with
        `twisterforge run scene.json --out DIR`. Save Scene writes the tornado in effect to
        a scene file. Sketch the core with the Core Points spline widget (drag its handles
        in the render view); edit the funnel's Keyframes table (time, z, r) or pick a
        Profile Preset, and watch the Profile output in a Line Chart View (X Array Name: z).
        Example scenes for the paper's figures are in Data/scenes/; the user guide is
        Documentation/user-guide.md.
      </Documentation>

      <OutputPort name="Core" index="0" />
      <OutputPort name="Particles" index="1" />
      <OutputPort name="Funnel" index="2" />
      <OutputPort name="Glyphs" index="3" />
      <OutputPort name="Profile" index="4" />
      <OutputPort name="Terrain" index="5" />
      <OutputPort name="Debris" index="6" />
      <OutputPort name="Solids" index="7" />

      <InputProperty name="Terrain" port_index="0" command="SetInputConnection"
                     null_on_empty="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData" />
          <DataType value="vtkPointSet" />
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="any" number_of_components="1"
                          optional="1" />
        <Hints>
          <Optional />
        </Hints>
        <Documentation>
          Optional terrain (SPEC §5). A 2D vtkImageData (nx × ny × 1, e.g. a DEM from the
          GDAL Raster Reader) whose Elevation Array gives the height of each sample, or a
          point set (vtkPolyData points or surface, unstructured grid) whose points are the
          (x, y, z) samples. With Terrain Type heightfield (or a scene file whose
          terrain.type is "heightfield") the samples are triangulated (CGAL 2D Delaunay in
          xy) and used instead of the Terrain File; with Terrain Type plane the input is
          ignored. Empty: the Terrain File.
        </Documentation>
      </InputProperty>
      <InputProperty name="Solids" port_index="1" command="SetInputConnection"
                     null_on_empty="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Hints>
          <Optional />
        </Hints>
        <Documentation>
          Optional: solid pieces (planks, walls, roofs, a vehicle box), each a closed triangle
          surface: the cells of one piece share a value of an integer cell array PieceId, or,
          without it, each connected component is a piece. Each becomes a rigid body (Bullet)
          of the Solids Density; touching pieces are held by breakable joints. Replaces the
          Solids Source.
        </Documentation>
      </InputProperty>
      <InputProperty name="DebrisSeeds" label="Debris Seeds" port_index="2"
                     command="SetInputConnection" null_on_empty="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Hints>
          <Optional />
        </Hints>
        <Documentation>
          Optional: points where debris pieces start (one at each point, at rest; on the
          ground when within 1 mm of it), instead of the Debris Count pieces of the emission
          disk.
        </Documentation>
      </InputProperty>

      <StringVectorProperty name="SceneFile" command="SetSceneFile" number_of_elements="1"
                            label="Scene File" default_values="">
        <FileListDomain name="files" />
        <Hints>
          <FileChooser extensions="json" file_description="TwisterForge scene" />
        </Hints>
        <Documentation>
          A TwisterForge scene file (JSON, version 1). When set, it defines the whole
          tornado: every property below is then ignored. Leave empty to build the tornado
          from the properties.
        </Documentation>
      </StringVectorProperty>

      <!-- Save: the scene in effect written back to a scene file -->
      <StringVectorProperty name="SaveSceneFile" command="SetSaveSceneFile" number_of_elements="1"
                            label="Save Scene File" default_values="">
        <FileListDomain name="files" />
        <Hints>
          <FileChooser extensions="json" file_description="TwisterForge scene" />
          <AcceptAnyFile />
        </Hints>
        <Documentation>
          Where Save Scene writes the scene (a JSON scene file, version 1). Choose or type a file
          name, press Apply, then Save Scene. Changing it does not recompute the tornado.
        </Documentation>
      </StringVectorProperty>
      <Property name="SaveScene" command="SaveScene" label="Save Scene"
                panel_widget="command_button">
        <Documentation>
          Writes the scene in effect — the Scene File's when one is set, otherwise the one the
          properties below describe, as last applied — to Save Scene File. Loading that file
          (Scene File) gives the same tornado, bit for bit. From pvpython:
          source.SaveSceneFile = "my.json"; source.InvokeCommand("SaveScene"). Errors (an
          invalid scene, an unwritable file) go to the Output Messages and leave an existing
          file as it was.
        </Documentation>
      </Property>

      <!-- Core -->
      <DoubleVectorProperty name="CorePoints" label="Core Points" command="AddCorePoint"
                            clean_command="RemoveAllCorePoints" repeat_command="1"
                            number_of_elements_per_command="3" use_index="0" number_of_elements="12"
                            default_values="0 0 0 60 0 300 200 40 650 260 80 1000">
        <Documentation>
          core.points: the control points of the initial core in metres, base first (on the
          ground for an anchored base), top last. At least two points; no two consecutive
          points may coincide. The curve through them is resampled by arc length into
          Segments equal segments.
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="Interpolation" command="SetInterpolation" number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="spline" />
          <Entry value="1" text="polyline" />
        </EnumerationDomain>
        <Documentation>
          core.interpolation: how the core points are joined — a smooth spline through them
          (centripetal Catmull–Rom) or straight lines.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Segments" command="SetSegments" number_of_elements="1"
                         default_values="64">
        <IntRangeDomain name="range" min="2" max="100000" />
        <Documentation>
          core.segments: number of segments of the core polyline after resampling
          (2 to 100000; the paper's cores have fewer than 100 vertices). The filament keeps
          its segment lengths near the initial length / Segments as it moves.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="Circulation" command="SetCirculation" number_of_elements="1"
                            default_values="1000">
        <DoubleRangeDomain name="range" min="-1e8" max="1e8" />
        <Documentation>
          core.circulation Γ in m²/s, nonzero, |Γ| ≤ 1e8. Its sign is the sense of rotation
          by the right-hand rule around the base-to-top direction (positive: counter-
          clockwise seen from above). Real tornadoes: about 1e4 to 1e5 m²/s.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="CoreRadiusFraction" label="Core Radius Fraction"
                            command="SetCoreRadiusFraction" number_of_elements="1"
                            default_values="0.0005">
        <DoubleRangeDomain name="range" min="0" max="0.05" />
        <Documentation>
          core.core_radius_fraction: the vortex core radius a as a fraction of the initial
          core length, in (0, 0.05]; default 0.0005 (0.05 %). Segments must stay at least
          four core radii long: Core Radius Fraction × Segments &lt; 0.25.
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="SelfAdvection" label="Self Advection" command="SetSelfAdvection"
                         number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          core.self_advection: on, the core bends and twists by the velocity it induces on
          itself; off (static core), it only translates with the wind.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="Wind" command="SetWind" number_of_elements="3"
                            default_values="0 0 0">
        <DoubleRangeDomain name="range" min="-1000 -1000 -1000" max="1000 1000 1000" />
        <Documentation>
          core.wind: a constant wind in m/s (each component within ±1000). The tornado
          moves with it; a tethered top moves with it only.
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="Top" command="SetTop" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="tethered" />
          <Entry value="1" text="free" />
        </EnumerationDomain>
        <Documentation>
          core.top: the top end, in the cloud. Tethered: it moves with the wind only (the
          parent storm). Free: it moves by the induced velocity too. A top end lying on the
          ground (a half ring) is anchored there instead.
        </Documentation>
      </IntVectorProperty>

      <!-- Funnel -->
      <DoubleVectorProperty name="Alpha" command="SetAlpha" number_of_elements="1"
                            default_values="50">
        <DoubleRangeDomain name="range" min="0" max="1e7" />
        <Documentation>
          funnel.alpha: strength α of the stream function Ψ = α (r − f(z)), in (0, 1e7]. It sets
          the updraft v_z = α / r̃ and the radial inflow v_r = α f'(z) / r̃.
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="Swirl" command="SetSwirl" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="biot_savart" />
          <Entry value="1" text="local" />
        </EnumerationDomain>
        <Documentation>
          funnel.swirl: the swirl of the funnel flow. biot_savart: the magnitude of the core's
          Biot–Savart velocity (with its image below the ground), as the paper specifies for a
          curved core. local: Γ / (2π r̃), cheaper.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="Keyframes" command="AddKeyframePoint"
                            clean_command="RemoveAllKeyframePoints" repeat_command="1"
                            number_of_elements_per_command="3" use_index="0" number_of_elements="12"
                            default_values="0 0 40 0 250 60 0 600 110 0 1000 180">
        <Documentation>
          funnel.keyframes as rows (time, z, r): consecutive rows with the same time form the
          profile r = f(z) of one keyframe (z in metres of arc length along the core from its
          base, strictly increasing; r &gt; 0). Keyframe times strictly increase. Profiles are
          natural cubic splines, blended in time by Catmull–Rom.
        </Documentation>
      </DoubleVectorProperty>

      <!-- Funnel: a profile preset to start from -->
      <IntVectorProperty name="ProfilePreset" label="Profile Preset" command="SetProfilePreset"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="keyframes" />
          <Entry value="1" text="cone" />
          <Entry value="2" text="v" />
          <Entry value="3" text="wedge" />
          <Entry value="4" text="cylinder" />
          <Entry value="5" text="hourglass" />
          <Entry value="6" text="c_shape" />
          <Entry value="7" text="shtern" />
        </EnumerationDomain>
        <Documentation>
          The funnel profile. keyframes (default): the Keyframes table. Any other entry is one of
          the engine's preset shapes of real tornadoes, used instead of the table as one keyframe
          at t = 0 from the ground (z = 0) to Preset Height, with radius Preset Base Radius at the
          ground, r = r0 g(z / height): cone g = 1 + 2s; v g = 1 + 8s; wedge g = 1 + 0.5s²
          (wide and squat: take r0 ≈ 0.4 × height); cylinder (rope) g = 1; hourglass
          g = 1 + 0.5s − 0.65 sin(πs); c_shape g = 1 + 0.5s + 0.8 sin(πs); shtern: the zero level
          set of Shtern's stream function. To edit a preset's points: pick it, then run the
          macro Macros &gt; Apply Profile Preset (Plugin/Macros, Documentation/user-guide.md):
          it fills the Keyframes table with them and sets Profile Preset back to keyframes.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="PresetHeight" label="Preset Height" command="SetPresetHeight"
                            number_of_elements="1" default_values="1000">
        <DoubleRangeDomain name="range" min="0" max="100000" />
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="ProfilePreset" value="0" inverse="1" />
        </Hints>
        <Documentation>
          The height (m of arc length along the core, from the ground) the preset profile spans,
          finite and &gt; 0; above it the radius stays constant. Default 1000 m.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="PresetBaseRadius" label="Preset Base Radius"
                            command="SetPresetBaseRadius" number_of_elements="1"
                            default_values="40">
        <DoubleRangeDomain name="range" min="0" max="10000" />
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="ProfilePreset" value="0" inverse="1" />
        </Hints>
        <Documentation>
          The preset profile's radius at the ground (m), finite and &gt; 0. Default 40 m.
        </Documentation>
      </DoubleVectorProperty>

      <!-- Particles -->
      <IntVectorProperty name="ParticlesPerStep" label="Particles Per Step" command="SetParticlesPerStep"
                         number_of_elements="1" default_values="10">
        <IntRangeDomain name="range" min="0" max="10000000" />
        <Documentation>
          particles.per_step: particles seeded at every step (dt), 0 to 1e7; 0 = no particles.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="ParticlesMax" label="Particles Max" command="SetParticlesMax"
                         number_of_elements="1" default_values="150000">
        <IntRangeDomain name="range" min="0" max="100000000" />
        <Documentation>
          particles.max: the particle cap, 0 to 1e8; when it is reached the oldest go first.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="ParticlesLifetime" label="Particles Lifetime" command="SetParticlesLifetime"
                            number_of_elements="1" default_values="30">
        <DoubleRangeDomain name="range" min="0" max="1e6" />
        <Documentation>
          particles.lifetime: seconds a particle lives, in (0, 1e6].
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="ParticlesSeed" label="Particles Seed" command="SetParticlesSeed"
                         number_of_elements="1" default_values="1">
        <IntRangeDomain name="range" min="0" />
        <Documentation>
          particles.seed: the random seed (&gt;= 0). Seeding is keyed by (seed, step, index), so
          a run does not depend on the thread count or the device.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="ParticlesEmit" label="Particles Emit" command="SetParticlesEmit"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="base" />
          <Entry value="1" text="core" />
        </EnumerationDomain>
        <Documentation>
          particles.emit: base seeds in the disk of radius k·f(0) on the ground around the
          core's foot; core seeds in the tube r &lt; k·f(z) around a random point of the core.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="ParticlesEmitRadiusFactor" label="Particles Emit Radius Factor"
                            command="SetParticlesEmitRadiusFactor" number_of_elements="1"
                            default_values="1">
        <DoubleRangeDomain name="range" min="0" max="100" />
        <Documentation>
          particles.emit_radius_factor: k in r &lt; k·f(z), in (0, 100].
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="ParticlesDevice" label="Particles Device" command="SetParticlesDevice"
                         number_of_elements="1" default_values="0" panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="auto" />
          <Entry value="1" text="cpu" />
          <Entry value="2" text="gpu" />
        </EnumerationDomain>
        <Documentation>
          particles.device: where the particle kernels run. auto: the GPU when the plug-in was
          built with OpenMP offload and a device is present, else the CPU threads; cpu; gpu
          (an error when no device is available). Results are the same on either.
        </Documentation>
      </IntVectorProperty>

      <!-- Time -->
      <DoubleVectorProperty name="Dt" label="Dt" command="SetDt" number_of_elements="1"
                            default_values="0.001">
        <DoubleRangeDomain name="range" min="0" max="1" />
        <Documentation>
          time.dt: the integration step of the core in seconds, in (0, 1]; default 0.001.
          Frame Interval must be a whole multiple of it.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="FrameInterval" label="Frame Interval" command="SetFrameInterval"
                            number_of_elements="1" default_values="0.04">
        <DoubleRangeDomain name="range" min="0" max="3600" />
        <Documentation>
          time.frame_interval: seconds between two output frames, in (0, 3600], a whole
          multiple of dt; default 0.04 (25 frames per simulated second).
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="Frames" command="SetFrames" number_of_elements="1"
                         default_values="100">
        <IntRangeDomain name="range" min="1" max="1000000" />
        <Documentation>
          time.frames: number of output frames (1 to 1000000); frame k is at
          t = k × Frame Interval.
        </Documentation>
      </IntVectorProperty>

      <!-- Terrain -->
      <IntVectorProperty name="TerrainType" label="Terrain Type" command="SetTerrainType"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="plane" />
          <Entry value="1" text="heightfield" />
        </EnumerationDomain>
        <Documentation>
          terrain.type: plane (the plane through Terrain Point with Terrain Normal; default
          z = 0) or heightfield (the triangulated surface of the Terrain input when one is
          connected, else of Terrain File).
        </Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="TerrainFile" label="Terrain File" command="SetTerrainFile"
                            number_of_elements="1" default_values="">
        <FileListDomain name="files" />
        <Hints>
          <FileChooser extensions="vti vtp csv" file_description="Height field or points" />
        </Hints>
        <Documentation>
          terrain.file: the height field of a heightfield terrain: a .vti image (2D, with the
          Terrain Array), a .vtp of (x, y, z) points, or a .csv of x,y,z rows. Not read when
          the Terrain input is connected.
        </Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="TerrainArray" label="Terrain Array" command="SetTerrainArray"
                            number_of_elements="1" default_values="elevation">
        <Documentation>
          terrain.array: the name of the elevation array of a .vti Terrain File (default
          "elevation"); for the Terrain input when no Elevation Array is selected.
        </Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="ElevationArray" label="Elevation Array"
                            command="SetInputArrayToProcess" number_of_elements="5"
                            element_types="0 0 0 0 2" animateable="0">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Terrain" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>
          The elevation array of an image on the Terrain input (point data, or cell data
          sampled at the cell centres). Not used for a point set, whose z coordinates are
          the elevations.
        </Documentation>
      </StringVectorProperty>
      <DoubleVectorProperty name="TerrainSimplifyError" label="Terrain Simplify Error"
                            command="SetTerrainSimplifyError" number_of_elements="1"
                            default_values="0" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="10000" />
        <Documentation>
          terrain.simplify_error: the vertical error ε in metres, in [0, 10000], to which the
          triangulated terrain is simplified (greedy insertion: no sample lies farther than ε
          above or below the surface). 0 (default) keeps every sample.
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="TerrainCollision" label="Terrain Collision"
                         command="SetTerrainCollision" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="remove" />
          <Entry value="1" text="slide" />
        </EnumerationDomain>
        <Documentation>
          terrain.collision (heightfield): what a particle whose step crosses the terrain
          does: remove (default) takes it out; slide lets it go on along the tangent plane at
          the crossing, on the surface. No particle is ever below the terrain.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="TerrainPoint" label="Terrain Point" command="SetTerrainPoint"
                            number_of_elements="3" default_values="0 0 0">
        <Documentation>
          terrain.point: a point of the flat ground plane (metres).
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="TerrainNormal" label="Terrain Normal" command="SetTerrainNormal"
                            number_of_elements="3" default_values="0 0 1">
        <Documentation>
          terrain.normal: the ground plane's normal, pointing into the air; nonzero
          (normalized on use). Default (0, 0, 1): the plane z = 0.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="TimestepValues" repeatable="1" information_only="1">
        <TimeStepsInformationHelper />
        <Documentation>The times of the frames.</Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="DebrisCount" label="Debris Count" command="SetDebrisCount"
                         number_of_elements="1" default_values="0">
        <IntRangeDomain name="range" min="0" max="10000000" />
        <Documentation>
          debris.count: pieces lying at rest on the ground at t = 0, uniform in the disk of
          radius Debris Emit Radius under the core's base (0: no debris). A piece lifts off
          where the wind exceeds the Debris Liftoff Speed and then moves by quadratic drag
          toward the local wind plus gravity, bouncing and sliding on the ground.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="DebrisMass" label="Debris Mass" command="SetDebrisMass"
                            number_of_elements="1" default_values="0.5">
        <DoubleRangeDomain name="range" min="0" max="1e6" />
        <Documentation>debris.mass: mass of a piece (kg), in (0, 1e6].</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="DebrisSize" label="Debris Size" command="SetDebrisSize"
                            number_of_elements="1" default_values="0.1">
        <DoubleRangeDomain name="range" min="0" max="100" />
        <Documentation>
          debris.size: diameter of a piece (m), in (0, 100]; its frontal area is π size²/4.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="DebrisDragCoefficient" label="Debris Drag Coefficient"
                            command="SetDebrisDragCoefficient" number_of_elements="1"
                            default_values="1">
        <DoubleRangeDomain name="range" min="0" max="100" />
        <Documentation>
          debris.drag_coefficient: C_d of the drag force ½ ρ C_d A |w| w (w the wind relative
          to the piece), in [0, 100]; 0.47 for a sphere, about 1.2 for a plate.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="DebrisLiftoffSpeed" label="Debris Liftoff Speed"
                            command="SetDebrisLiftoffSpeed" number_of_elements="1"
                            default_values="15">
        <DoubleRangeDomain name="range" min="0" max="1e4" />
        <Documentation>
          debris.liftoff_speed: a resting piece lifts off where the wind speed exceeds this
          (m/s), in [0, 1e4].
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="DebrisRestitution" label="Debris Restitution"
                            command="SetDebrisRestitution" number_of_elements="1"
                            default_values="0.3">
        <DoubleRangeDomain name="range" min="0" max="1" />
        <Documentation>
          debris.restitution: e, the ratio of the normal speeds after and before a bounce, in
          [0, 1] (a piece dropped from height h rebounds to e² h).
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="DebrisFriction" label="Debris Friction"
                            command="SetDebrisFriction" number_of_elements="1"
                            default_values="0.6">
        <DoubleRangeDomain name="range" min="0" max="100" />
        <Documentation>
          debris.friction: μ, Coulomb friction with the ground, in [0, 100]: a contact takes at
          most μ × its normal impulse off the tangential speed.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="DebrisEmitRadius" label="Debris Emit Radius"
                            command="SetDebrisEmitRadius" number_of_elements="1"
                            default_values="100">
        <DoubleRangeDomain name="range" min="0" max="1e6" />
        <Documentation>
          debris.emit_radius: radius (m) of the disk on the ground the pieces start in, in
          (0, 1e6].
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="DebrisSeed" label="Debris Seed" command="SetDebrisSeed"
                         number_of_elements="1" default_values="1">
        <IntRangeDomain name="range" min="0" />
        <Documentation>debris.seed: the random seed of the emission disk (&gt;= 0).</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="SolidsSource" label="Solids Source" command="SetSolidsSource"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="none" />
          <Entry value="1" text="house" />
        </EnumerationDomain>
        <Documentation>
          solids.source: none, or a house of wooden planks (four walls of horizontal planks and
          a flat roof) at Solids Position. Pieces of your own: connect them to the Solids
          input.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="SolidsPosition" label="Solids Position"
                            command="SetSolidsPosition" number_of_elements="3"
                            default_values="60 0 0">
        <Documentation>solids.position: the centre of the house's floor (on the ground).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SolidsHouseSize" label="Solids House Size"
                            command="SetSolidsHouseSize" number_of_elements="3"
                            default_values="6 4 3">
        <Documentation>
          solids.house_size: width (x), depth (y) and wall height (z) of the house (m), each
          in (0, 1000].
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SolidsPlankThickness" label="Solids Plank Thickness"
                            command="SetSolidsPlankThickness" number_of_elements="1"
                            default_values="0.05">
        <DoubleRangeDomain name="range" min="0" max="100" />
        <Documentation>solids.plank_thickness: m, below half the house's width and depth.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SolidsPlankHeight" label="Solids Plank Height"
                            command="SetSolidsPlankHeight" number_of_elements="1"
                            default_values="0.25">
        <DoubleRangeDomain name="range" min="0" max="100" />
        <Documentation>
          solids.plank_height: height of a wall plank and width of a roof plank (m), at most
          the wall height.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SolidsDensity" label="Solids Density" command="SetSolidsDensity"
                            number_of_elements="1" default_values="500">
        <DoubleRangeDomain name="range" min="0" max="1e5" />
        <Documentation>
          solids.density: kg/m³ of the pieces, in (0, 1e5] (wood 400–700); a piece's mass is
          its volume times this.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SolidsDragCoefficient" label="Solids Drag Coefficient"
                            command="SetSolidsDragCoefficient" number_of_elements="1"
                            default_values="1.2">
        <DoubleRangeDomain name="range" min="0" max="100" />
        <Documentation>
          solids.drag_coefficient: C of the pressure ½ ρ C (w·n)² on every windward face of a
          piece (w the wind relative to the face, n its normal), in [0, 100].
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SolidsJointBreakingForce" label="Solids Joint Breaking Force"
                            command="SetSolidsJointBreakingForce" number_of_elements="1"
                            default_values="20000">
        <DoubleRangeDomain name="range" min="0" max="1e12" />
        <Documentation>
          solids.joint_breaking_force: a joint between touching pieces (or a piece and the
          ground) snaps, for good, when in one step the impulse of any of its constraint rows
          passes this force × time.dt (N), in (0, 1e12].
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="SolidsAnchorToGround" label="Solids Anchor To Ground"
                         command="SetSolidsAnchorToGround" number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          solids.anchor_to_ground: pieces touching the ground are held to it by breakable
          joints (a foundation).
        </Documentation>
      </IntVectorProperty>

      <PropertyGroup label="Scene">
        <Property name="SceneFile" />
        <Property name="SaveSceneFile" />
        <Property name="SaveScene" />
      </PropertyGroup>
      <!-- Sketching the core: ParaView's interactive spline widget (the Spline Source's) on
           CorePoints: a table of the points in the panel and draggable handles in the view. -->
      <PropertyGroup label="Core Points" panel_widget="InteractiveSpline">
        <Property function="HandlePositions" name="CorePoints" />
        <Documentation>
          Sketch the core: drag the spline's handles in the render view, or edit the table
          (X, Y, Z in metres, base first). Keys: P places the selected point on the surface
          under the mouse, 1 and 2 the first and the last point. With Auto Apply on, the core
          is resampled and the tornado recomputed as the handles move; otherwise press Apply.
        </Documentation>
      </PropertyGroup>
      <PropertyGroup label="Core">
        <Property name="Interpolation" />
        <Property name="Segments" />
        <Property name="Circulation" />
        <Property name="CoreRadiusFraction" />
        <Property name="SelfAdvection" />
        <Property name="Wind" />
        <Property name="Top" />
      </PropertyGroup>
      <PropertyGroup label="Funnel">
        <Property name="Alpha" />
        <Property name="Swirl" />
        <Property name="Keyframes" />
        <Property name="ProfilePreset" />
        <Property name="PresetHeight" />
        <Property name="PresetBaseRadius" />
      </PropertyGroup>
      <PropertyGroup label="Particles">
        <Property name="ParticlesPerStep" />
        <Property name="ParticlesMax" />
        <Property name="ParticlesLifetime" />
        <Property name="ParticlesSeed" />
        <Property name="ParticlesEmit" />
        <Property name="ParticlesEmitRadiusFactor" />
        <Property name="ParticlesDevice" />
      </PropertyGroup>
      <PropertyGroup label="Time">
        <Property name="Dt" />
        <Property name="FrameInterval" />
        <Property name="Frames" />
      </PropertyGroup>
      <PropertyGroup label="Terrain">
        <Property name="Terrain" />
        <Property name="TerrainType" />
        <Property name="TerrainPoint" />
        <Property name="TerrainNormal" />
        <Property name="TerrainFile" />
        <Property name="TerrainArray" />
        <Property name="ElevationArray" />
        <Property name="TerrainSimplifyError" />
        <Property name="TerrainCollision" />
      </PropertyGroup>
      <PropertyGroup label="Debris">
        <Property name="DebrisSeeds" />
        <Property name="DebrisCount" />
        <Property name="DebrisMass" />
        <Property name="DebrisSize" />
        <Property name="DebrisDragCoefficient" />
        <Property name="DebrisLiftoffSpeed" />
        <Property name="DebrisRestitution" />
        <Property name="DebrisFriction" />
        <Property name="DebrisEmitRadius" />
        <Property name="DebrisSeed" />
      </PropertyGroup>
      <PropertyGroup label="Solids">
        <Property name="Solids" />
        <Property name="SolidsSource" />
        <Property name="SolidsPosition" />
        <Property name="SolidsHouseSize" />
        <Property name="SolidsPlankThickness" />
        <Property name="SolidsPlankHeight" />
        <Property name="SolidsDensity" />
        <Property name="SolidsDragCoefficient" />
        <Property name="SolidsJointBreakingForce" />
        <Property name="SolidsAnchorToGround" />
      </PropertyGroup>

      <Hints>
        <ShowInMenu category="TwisterForge" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>

  <ProxyGroup name="filters">
    <SourceProxy name="TornadoVelocity" class="vtkTornadoVelocity" label="Tornado Velocity">
      <Documentation
        short_help="Samples a tornado's funnel flow at the points of any dataset."
        long_help="Adds the TwisterForge funnel velocity and stream function to a dataset.">
        Tornado Velocity evaluates the flow around a TwisterForge tornado — the
        stream-function funnel flow around its curved core, at the pipeline time — at every
        point of its input, and adds the point arrays Velocity (m/s), Speed, StreamFunction,
        RadialDistance (distance to the core's local axis) and ArcLength (arc length along the core). Apply it to
        a grid (e.g. a Wavelet or an Image Data source) and use Stream Tracer, Glyph, Contour
        or volume rendering on the result. The tornado is the Core output of a Tornado source
        connected to the second input (Tornado), or a Scene File that the filter runs itself.
      </Documentation>
      <InputProperty name="Input" port_index="0" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkDataSet" />
        </DataTypeDomain>
        <Documentation>The points at which the flow is sampled.</Documentation>
      </InputProperty>
      <InputProperty name="Tornado" port_index="1" command="SetInputConnection"
                     null_on_empty="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Hints>
          <Optional />
        </Hints>
        <Documentation>
          Optional: the Core output (port 0) of a Tornado source. When connected, its scene
          and core at the current time are used and the Scene File is ignored.
        </Documentation>
      </InputProperty>
      <StringVectorProperty name="SceneFile" command="SetSceneFile" number_of_elements="1"
                            label="Scene File" default_values="">
        <FileListDomain name="files" />
        <Hints>
          <FileChooser extensions="json" file_description="TwisterForge scene" />
        </Hints>
        <Documentation>
          A TwisterForge scene file, used when no Tornado is connected: the filter runs the
          scene to the pipeline time itself.
        </Documentation>
      </StringVectorProperty>
      <DoubleVectorProperty name="TimestepValues" repeatable="1" information_only="1">
        <TimeStepsInformationHelper />
      </DoubleVectorProperty>
      <Hints>
        <ShowInMenu category="TwisterForge" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
