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
        funnel flow (Velocity, Speed, StreamFunction, ParticleId, ParticleAge, r, z; use
        Temporal Particles To Pathlines on it for trails), port 2 (Funnel) the funnel surface,
        the profile swept around the curved core (StreamFunction, Velocity, Height), port 3
        (Glyphs) velocity samples around the core for the Glyph filter, port 4 (Profile) a
        table of the profile keyframes and the current profile for a Line Chart View.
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
          set of Shtern's stream function. To edit a preset's points, Save Scene and load the
          saved keyframes into the table (Documentation/user-guide.md).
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
        <Property name="TerrainPoint" />
        <Property name="TerrainNormal" />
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
        r (distance to the core's local axis) and z (arc length along the core). Apply it to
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
