#!/usr/bin/env pvpython
"""TwisterForge's particle advection against ParaView's own tracers on the same flow.

    pvpython scripts/peer_compare.py [--seeds N] [--steps K] [--dt DT] [--grid G]
                                     [--swirl local|biot_savart] [--threads T]
                                     [--refine R] [--scene SCENE.json] [--json OUT]
    pvpython scripts/peer_compare.py --moving-core [--seeds N] [--frames F] [--grid G]
                                     [--substeps S] [--error-seeds E] [--self-check]
                                     [--swirl local|biot_savart] [--threads T]
                                     [--scene SCENE.json] [--json OUT]

Part 1 (default): the steady flow of a static core, particle-steps per second. Part 2
(--moving-core): the scene as it runs, the core moving by its own dynamics, per frame.

The target (theory.md §8.1): against ParaView's own tracers (Particle Tracer; Stream Tracer for
a steady field) advecting the same field sampled on a grid, both using all cores, at least 30
times the particle-steps per second, with a smaller trajectory error.

1. The scene (default Data/scenes/default.json) with a static core (self_advection false, no
   wind): a steady flow. Its velocity is sampled on a G^3 image (default 64^3) covering the
   funnel by the plug-in's Tornado Velocity filter (Filters > TwisterForge) at t = 0.
2. N seeds (default 20000), uniformly in the funnel tube r in [10 m, f(z)] around the core
   (the core polyline is the Tornado Velocity's own, read back from its r and z arrays: a seed
   is kept where the sampled r < f).
3. Advected K steps of DT (default 100 x 0.002 s: the swirl turns a seed at r = 10 m by
   0.08 rad a step) by
     - ParaView's Particle Tracer (vtkParticleTracer, RK2, the sampled field given at the K+1
       times 0, DT, ..., K DT, static mesh and seeds), and
     - ParaView's Stream Tracer (vtkStreamTracer, RK2, step length |v(seed)| DT in length
       units, at most K steps: a streamline is a trajectory of a steady field),
   both with VTK's SMP backend STDThread on T threads (default: all cores), and by
     - TwisterForge (twisterforge bench --seeds: RK2 on the exact flow, the same field
       evaluated analytically, T threads).
4. Reference: TwisterForge's exact field (Biot-Savart swirl without the tree), RK2 with DT/R
   (R = 16: the time-step error ~R^2 = 256 times smaller than DT's).
Reported: particle-steps per second of each (N K / wall time of the advection alone; the grid
sampling is not counted for ParaView, the flow snapshot per step is for TwisterForge), the
ratio TwisterForge / ParaView, and each one's trajectory error against the reference (median
and 95th percentile of the end-point distance; for the Stream Tracer, at the streamline's own
integration time, up to K DT).

Part 2, --moving-core: what a ParaView user does without TwisterForge's particles, against our
own frame loop, per frame of the scene (default Data/scenes/default.json: 40 ms frames, the core
moving by self-advection and the wind), its emission off (only the seeds move):
1. The box: the funnel (1.3 x its largest radius) around the core at t = 0 and at t = F frames
   (the Tornado source's Core), from the ground up; an image of cubic cells with G points
   (default 256) along its longest side.
2. N seeds (default 20000) uniform in the funnel tube at t = 0 (r in [10 m, f(z)], z in
   (10 m, 0.9 L); the r and z that Tornado Velocity gives uniform candidates in the box).
3. F frames (default 25 = 1 s) of
     - ParaView's route: Tornado Velocity (SceneFile: it runs the scene's core itself) on the
       image, resampled at every time it announces (the scene's frames; --substeps S: frames
       of frame_interval / S, S resamplings a frame), and ParaView's Particle Tracer filter
       over it as it comes (its defaults: RK4, two steps an interval, linear in time between
       two samples; static seeds and mesh, no vorticity), updated frame by frame as the
       animation does; VTK SMP STDThread on T threads, Tornado Velocity's OpenMP on T;
     - our frame loop: TornadoSimulation::advanceTo (twisterforge bench --frames --seeds,
       the scene's adaptive particle steps, and the fixed 1 ms steps), T threads.
   Per frame: wall and CPU time of the whole frame (ParaView: the resampling, timed apart,
   plus the tracer's advance; ours: core dynamics, snapshots and particle steps); the median
   over frames 2 .. F (the first two of ParaView's sample two time steps and none).
4. Accuracy: the end points after F frames of E seeds (default 2000, every floor(N/E)-th)
   against the bench's reference (our field, RK2 steps of 1/16 ms on a time axis of 1/8 ms:
   the core's instants and the snapshot every 1/8 ms): median, 95th percentile and largest distance, a particle lost (left the
   grid) counted as infinitely far. --self-check: the reference run again on 1 thread, its
   error against the first reported (0: the same bits).
Reported: the frame times, the ratio ParaView's route / ours (wall and CPU) and the errors.
"""
import argparse
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, ".."))
BUILD = os.environ.get("TF_BUILD", os.path.join(ROOT, "build"))

# VTK reads the SMP backend from the environment when it starts: run again with it set.
if os.environ.get("VTK_SMP_BACKEND_IN_USE") != "STDThread":
    import shutil
    env = dict(os.environ, VTK_SMP_BACKEND_IN_USE="STDThread")
    # Tornado Velocity samples with OpenMP: its threads wait passively too (run_cli), as many
    # as --threads.
    env.setdefault("OMP_WAIT_POLICY", "passive")
    for i, arg in enumerate(sys.argv[:-1]):
        if arg == "--threads":
            env["OMP_NUM_THREADS"] = sys.argv[i + 1]
    pvpython = shutil.which("pvpython") or "pvpython"
    os.execvpe(pvpython, [pvpython, os.path.abspath(__file__)] + sys.argv[1:], env)

from paraview.simple import LoadPlugin, TrivialProducer, servermanager  # noqa: E402
import paraview.simple as pvs  # noqa: E402
from vtkmodules.numpy_interface import dataset_adapter as dsa  # noqa: E402
from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase  # noqa: E402
from vtkmodules.vtkCommonCore import vtkPoints, vtkSMPTools  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPolyData, vtkCellArray  # noqa: E402
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline  # noqa: E402
from vtkmodules.vtkFiltersFlowPaths import (vtkParticleTracer, vtkParticleTracerBase,  # noqa: E402
                                            vtkStreamTracer)
import numpy as np  # noqa: E402


def parse():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--moving-core", action="store_true",
                   help="the moving-core case, per frame (the docstring's second part)")
    p.add_argument("--seeds", type=int, default=20000)
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--dt", type=float, default=0.002)
    p.add_argument("--grid", type=int, default=None,
                   help="static: G^3 points (default 64); moving core: G points along the "
                        "box's longest side, cubic cells (default 256)")
    p.add_argument("--frames", type=int, default=25,
                   help="moving core: frames run by each route; the errors at their end "
                        "(default 25: 1 s of the default scene)")
    p.add_argument("--substeps", type=int, default=1,
                   help="moving core: ParaView's resamplings a frame (default 1: the scene's "
                        "frames; S: Tornado Velocity announces times frame_interval / S)")
    p.add_argument("--error-seeds", type=int, default=2000,
                   help="moving core: the seeds whose end points are checked (every "
                        "floor(N/E)-th; default 2000)")
    p.add_argument("--self-check", action="store_true",
                   help="moving core: run our reference a second time on 1 thread and report "
                        "its error against the first (0 when the accuracy check is sound)")
    p.add_argument("--swirl", choices=["local", "biot_savart"], default="biot_savart")
    p.add_argument("--threads", type=int, default=os.cpu_count())
    p.add_argument("--refine", type=int, default=16)
    p.add_argument("--scene", default=os.path.join(ROOT, "Data", "scenes", "default.json"))
    p.add_argument("--json", default="")
    p.add_argument("--plugin", default=os.path.join(BUILD, "lib", "paraview-plugins",
                                                    "TwisterForge", "TwisterForge.so"))
    p.add_argument("--cli", default=os.path.join(BUILD, "bin", "twisterforge"))
    a = p.parse_args()
    if a.grid is None:
        a.grid = 256 if a.moving_core else 64
    for name in ("seeds", "steps", "frames", "substeps", "error_seeds", "threads", "refine"):
        if getattr(a, name) < 1:
            p.error("--%s must be >= 1, got %d" % (name.replace("_", "-"), getattr(a, name)))
    if a.grid < 4:
        p.error("--grid must be >= 4, got %d" % a.grid)
    return a


def steady_scene(path, swirl, work):
    with open(path) as f:
        scene = json.load(f)
    scene.setdefault("core", {})["self_advection"] = False
    scene["core"]["wind"] = [0.0, 0.0, 0.0]
    scene.setdefault("funnel", {})["swirl"] = swirl
    scene.setdefault("particles", {})["per_step"] = 0
    out = os.path.join(work, "steady.json")
    with open(out, "w") as f:
        json.dump(scene, f, indent=1)
    return scene, out


def funnel_box(scene, margin):
    pts = np.array(scene["core"]["points"], dtype=float)
    rmax = max(r for k in scene["funnel"]["keyframes"] for (_, r) in k["profile"])
    lo = pts.min(axis=0) - margin * rmax
    hi = pts.max(axis=0) + margin * rmax
    lo[2] = 0.0
    return lo, hi, rmax


def profile_radius(scene, z):
    prof = scene["funnel"]["keyframes"][0]["profile"]
    zs = [a for a, _ in prof]
    rs = [b for _, b in prof]
    return float(np.interp(z, zs, rs))


def sample_grid(plugin, scene_file, lo, hi, n):
    LoadPlugin(plugin, remote=False, ns=globals())
    img = vtkImageData()
    img.SetDimensions(n, n, n)
    img.SetOrigin(*lo)
    img.SetSpacing(*[(hi[k] - lo[k]) / (n - 1) for k in range(3)])
    producer = TrivialProducer()
    producer.GetClientSideObject().SetOutput(img)
    tv = globals()["TornadoVelocity"](Input=producer)
    tv.SceneFile = scene_file
    t0 = time.perf_counter()
    tv.UpdatePipeline(0.0)
    seconds = time.perf_counter() - t0
    sampled = vtkImageData()
    sampled.DeepCopy(tv.GetClientSideObject().GetOutputDataObject(0))
    if not sampled.GetPointData().GetArray("Velocity"):
        raise SystemExit("peer_compare: Tornado Velocity produced no Velocity array")
    sampled.GetPointData().SetActiveVectors("Velocity")
    return sampled, seconds


def make_seeds(scene, sampled, count, rng):
    """Seeds in the funnel tube: random grid-cell positions kept where r in [5, f(z)]."""
    data = dsa.WrapDataObject(sampled)
    r = np.asarray(data.PointData["RadialDistance"])
    z = np.asarray(data.PointData["ArcLength"])
    pts = np.array([sampled.GetPoint(i) for i in range(sampled.GetNumberOfPoints())])
    f = np.array([profile_radius(scene, zz) for zz in z])
    length = max(k for (k, _) in scene["funnel"]["keyframes"][0]["profile"])
    inside = np.nonzero((r >= 10.0) & (r <= f) & (z > 10.0) & (z < 0.9 * length))[0]
    if inside.size == 0:
        raise SystemExit("peer_compare: no grid point inside the funnel")
    spacing = np.array(sampled.GetSpacing())
    seeds = []
    while len(seeds) < count:
        i = inside[rng.randrange(inside.size)]
        seeds.append(pts[i] + (np.array([rng.random(), rng.random(), rng.random()]) - 0.5) * spacing)
    return np.array(seeds)


def polydata(points):
    pd = vtkPolyData()
    vp = vtkPoints()
    vp.SetDataTypeToDouble()
    for p in points:
        vp.InsertNextPoint(*p)
    verts = vtkCellArray()
    for i in range(len(points)):
        verts.InsertNextCell(1)
        verts.InsertCellPoint(i)
    pd.SetPoints(vp)
    pd.SetVerts(verts)
    return pd


class SteadySource(VTKPythonAlgorithmBase):
    """The sampled image, the same at every one of the given times (for the Particle Tracer)."""

    def __init__(self, image, times):
        VTKPythonAlgorithmBase.__init__(self, nInputPorts=0, nOutputPorts=1,
                                        outputType="vtkImageData")
        self.image = image
        self.times = list(times)

    def RequestInformation(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        info.Set(vtkStreamingDemandDrivenPipeline.WHOLE_EXTENT(), self.image.GetExtent(), 6)
        info.Set(vtkStreamingDemandDrivenPipeline.TIME_STEPS(), self.times, len(self.times))
        info.Set(vtkStreamingDemandDrivenPipeline.TIME_RANGE(), [self.times[0], self.times[-1]], 2)
        return 1

    def RequestData(self, request, inInfo, outInfo):
        out = vtkImageData.GetData(outInfo, 0)
        out.ShallowCopy(self.image)
        return 1


def run_cli(cli, args):
    cmd = [cli, "bench"] + args
    # Passive waiting at OpenMP barriers (as VTK's STDThread pool blocks): on a machine shared
    # with other programs, spinning threads wait for a descheduled partner at every step.
    env = dict(os.environ)
    env.setdefault("OMP_WAIT_POLICY", "passive")
    res = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if res.returncode != 0:
        raise SystemExit("peer_compare: %s failed:\n%s" % (" ".join(cmd), res.stderr))
    line = res.stdout.strip().splitlines()[-1]
    return dict(f.split("=", 1) for f in line.split()[1:] if "=" in f)


def read_points(path):
    return np.loadtxt(path, ndmin=2)


def read_trajectory(path, n):
    data = np.loadtxt(path, ndmin=2)
    steps = sorted(set(int(s) for s in data[:, 0]))
    traj = np.zeros((len(steps), n, 3))
    for row in data:
        traj[steps.index(int(row[0])), int(row[1])] = row[2:5]
    return np.array(steps), traj


def stats(err):
    err = np.asarray(err)
    err = err[np.isfinite(err)]
    if err.size == 0:
        return {"median_m": float("nan"), "p95_m": float("nan"), "max_m": float("nan")}
    return {"median_m": float(np.median(err)), "p95_m": float(np.percentile(err, 95)),
            "max_m": float(err.max())}


def static_case(a):
    vtkSMPTools.Initialize(a.threads)
    work = tempfile.mkdtemp(prefix="tf-peer-")
    rng = random.Random(7)
    scene, scene_file = steady_scene(a.scene, a.swirl, work)
    lo, hi, _ = funnel_box(scene, 1.3)
    sampled, sample_seconds = sample_grid(a.plugin, scene_file, lo, hi, a.grid)
    seeds = make_seeds(scene, sampled, a.seeds, rng)
    n, k, dt = len(seeds), a.steps, a.dt
    seeds_file = os.path.join(work, "seeds.txt")
    np.savetxt(seeds_file, seeds, fmt="%.17g")
    print("peer_compare: %d seeds, %d steps of %g s, grid %d^3 over [%s] .. [%s], swirl %s, "
          "%d threads (VTK SMP %s)" % (n, k, dt, a.grid, " ".join("%.0f" % v for v in lo),
                                       " ".join("%.0f" % v for v in hi), a.swirl, a.threads,
                                       vtkSMPTools.GetBackend()), flush=True)
    print("  Tornado Velocity sampled %d points in %.2f s (not counted below)"
          % (a.grid ** 3, sample_seconds), flush=True)

    # The reference: TwisterForge's exact field, RK2 with dt / R, positions every R/4 steps.
    every = max(1, a.refine // 4)
    ref_traj_file = os.path.join(work, "reference.txt")
    run_cli(a.cli, ["--scene", scene_file, "--swirl", "scene", "--exact", "--seeds", seeds_file,
                    "--steps", str(k * a.refine), "--dt", repr(dt / a.refine),
                    "--threads", str(a.threads), "--trajectory", ref_traj_file,
                    "--every", str(every)])
    ref_steps, ref_traj = read_trajectory(ref_traj_file, n)
    ref_times = ref_steps * (dt / a.refine)

    def reference_at(i, t):
        t = min(max(t, 0.0), ref_times[-1])
        j = min(int(np.searchsorted(ref_times, t)), len(ref_times) - 1)
        if j == 0:
            return ref_traj[0, i]
        w = (t - ref_times[j - 1]) / (ref_times[j] - ref_times[j - 1])
        return (1 - w) * ref_traj[j - 1, i] + w * ref_traj[j, i]

    results = {}

    # TwisterForge (tree swirl with its default tolerance).
    ours_file = os.path.join(work, "ours.txt")
    kv = run_cli(a.cli, ["--scene", scene_file, "--swirl", "scene", "--seeds", seeds_file,
                         "--steps", str(k), "--dt", repr(dt), "--threads", str(a.threads),
                         "--out", ours_file])
    ours = read_points(ours_file)
    err = [np.linalg.norm(ours[i] - reference_at(i, k * dt)) for i in range(n)]
    step_s = float(kv["step_ms"]) * 1e-3
    results["TwisterForge"] = {"particle_steps_per_s": float(kv["particle_steps_per_s"]),
                               "seconds": step_s * k, "cpu_ms_per_step": float(kv["cpu_ms_per_step"]),
                               "error": stats(err)}

    # ParaView Particle Tracer.
    seeds_pd = polydata(seeds)
    source = SteadySource(sampled, [i * dt for i in range(k + 1)])
    pt = vtkParticleTracer()
    pt.SetInputConnection(0, source.GetOutputPort())
    pt.SetInputData(1, seeds_pd)
    pt.SetInputArrayToProcess(0, 0, 0, 0, "Velocity")
    pt.SetIntegratorType(vtkParticleTracerBase.RUNGE_KUTTA2)
    pt.SetStaticSeeds(True)
    pt.SetMeshOverTimeToStatic()
    pt.SetIgnorePipelineTime(True)
    pt.SetStartTime(0.0)
    pt.SetTerminationTime(k * dt)
    pt.SetForceReinjectionEveryNSteps(0)
    pt.SetComputeVorticity(False)
    t0 = time.perf_counter()
    pt.Update()
    pt_seconds = time.perf_counter() - t0
    out = dsa.WrapDataObject(pt.GetOutputDataObject(0))
    ids = np.asarray(out.PointData["ParticleId"]).astype(int) if out.GetNumberOfPoints() else []
    pts = np.asarray(out.Points) if out.GetNumberOfPoints() else []
    err = [float("nan")] * n
    for j, pid in enumerate(ids):
        if 0 <= pid < n:
            err[pid] = np.linalg.norm(pts[j] - reference_at(pid, k * dt))
    lost = sum(1 for e in err if not math.isfinite(e))
    results["ParaView Particle Tracer"] = {"particle_steps_per_s": n * k / pt_seconds,
                                           "seconds": pt_seconds, "error": stats(err),
                                           "particles_lost": lost}

    # ParaView Stream Tracer (steady field: a streamline is a trajectory).
    speed = np.linalg.norm(ours - seeds, axis=1) / (k * dt)  # typical |v| along the path
    st = vtkStreamTracer()
    st.SetInputData(sampled)
    st.SetSourceData(seeds_pd)
    st.SetInputArrayToProcess(0, 0, 0, 0, "Velocity")
    st.SetIntegratorTypeToRungeKutta2()
    st.SetIntegrationStepUnit(vtkStreamTracer.LENGTH_UNIT)
    st.SetInitialIntegrationStep(float(np.median(speed)) * dt)
    st.SetMaximumNumberOfSteps(k)
    st.SetMaximumPropagation(1e12)
    st.SetTerminalSpeed(1e-12)
    st.SetIntegrationDirectionToForward()
    st.SetComputeVorticity(False)
    t0 = time.perf_counter()
    st.Update()
    st_seconds = time.perf_counter() - t0
    lines = st.GetOutput()
    times = lines.GetPointData().GetArray("IntegrationTime")
    seed_ids = lines.GetCellData().GetArray("SeedIds")
    err = [float("nan")] * n
    steps_taken = 0
    for c in range(lines.GetNumberOfCells()):
        cell = lines.GetCell(c)
        m = cell.GetNumberOfPoints()
        if m < 2:
            continue
        steps_taken += m - 1
        sid = int(seed_ids.GetTuple1(c))
        # the last point at or before K dt
        best = None
        for q in range(m):
            pid = cell.GetPointId(q)
            if times.GetTuple1(pid) <= k * dt + 1e-12:
                best = pid
        if best is None or not (0 <= sid < n):
            continue
        t = times.GetTuple1(best)
        err[sid] = np.linalg.norm(np.array(lines.GetPoint(best)) - reference_at(sid, t))
    results["ParaView Stream Tracer"] = {"particle_steps_per_s": steps_taken / st_seconds,
                                         "seconds": st_seconds, "error": stats(err),
                                         "steps_taken": steps_taken}

    ours_rate = results["TwisterForge"]["particle_steps_per_s"]
    print("\n%-26s %16s %10s %12s %12s %10s" % ("", "particle-steps/s", "ratio", "err median",
                                              "err p95", "err max"))
    for name, r in results.items():
        e = r["error"]
        ratio = ours_rate / r["particle_steps_per_s"]
        r["ratio_twisterforge_over_this"] = ratio
        print("%-26s %16.3g %10.1f %10.3g m %10.3g m %8.3g m" % (name, r["particle_steps_per_s"],
              ratio, e["median_m"], e["p95_m"], e["max_m"]))
    print("(ratio = TwisterForge's particle-steps/s over this one's; errors: end-point distance "
          "to the dt/%d reference)" % a.refine)
    report = {"seeds": n, "steps": k, "dt": dt, "grid": a.grid, "swirl": a.swirl,
              "threads": a.threads, "smp_backend": vtkSMPTools.GetBackend(),
              "sampling_seconds": sample_seconds, "results": results,
              "load_average": os.getloadavg()}
    if a.json:
        with open(a.json, "w") as f:
            json.dump(report, f, indent=1)
    import shutil
    shutil.rmtree(work, ignore_errors=True)


def edit_scene(path, swirl, work, name, frame_divisor=1, frames=None):
    """The scene with the given swirl and without emission (only the seeds move), written to
    work/name; frame_divisor S: frames of frame_interval / S (the core's steps unchanged)."""
    with open(path) as f:
        scene = json.load(f)
    scene.setdefault("funnel", {})["swirl"] = swirl
    particles = scene.setdefault("particles", {})
    particles["per_step"] = 0
    particles["condensation_per_step"] = 0
    t = scene.setdefault("time", {})
    interval = t.get("frame_interval", 0.04)
    dt = t.get("dt", 0.001)
    if frame_divisor > 1:
        steps = interval / frame_divisor / dt
        if abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
            raise SystemExit("peer_compare: --substeps %d: frame_interval / S = %g s is not a "
                             "whole number of core steps of %g s" % (frame_divisor,
                                                                      interval / frame_divisor, dt))
        t["frame_interval"] = interval / frame_divisor
    if frames is not None:
        t["frames"] = max(int(t.get("frames", 0)), frames)
    out = os.path.join(work, name)
    with open(out, "w") as f:
        json.dump(scene, f, indent=1)
    return scene, out


def core_points(scene_file, times):
    """The Tornado source's core (its Core output) at each of the times: one (n, 3) array each."""
    tornado = globals()["Tornado"](SceneFile=scene_file)
    cores = []
    for t in times:
        tornado.UpdatePipeline(t)
        core = servermanager.Fetch(tornado)
        cores.append(np.array([core.GetPoint(i) for i in range(core.GetNumberOfPoints())]))
    pvs.Delete(tornado)
    return cores


def tube_seeds(scene, scene_file, lo, hi, count, rng):
    """`count` seeds uniform in the funnel tube at t = 0 (r in [10 m, f(z)], z in
    (10 m, 0.9 L)): uniform candidates in the box, kept by the r and z that Tornado Velocity
    gives them."""
    length = max(k for (k, _) in scene["funnel"]["keyframes"][0]["profile"])
    kept = []
    while sum(len(k) for k in kept) < count:
        cand = np.column_stack([[rng.uniform(lo[c], hi[c]) for _ in range(20 * count)]
                                for c in range(3)])
        producer = TrivialProducer()
        producer.GetClientSideObject().SetOutput(polydata(cand))
        tv = globals()["TornadoVelocity"](Input=producer)
        tv.SceneFile = scene_file
        tv.UpdatePipeline(0.0)
        data = dsa.WrapDataObject(tv.GetClientSideObject().GetOutputDataObject(0))
        r = np.asarray(data.PointData["RadialDistance"])
        z = np.asarray(data.PointData["ArcLength"])
        f = np.interp(z, [a for a, _ in scene["funnel"]["keyframes"][0]["profile"]],
                      [b for _, b in scene["funnel"]["keyframes"][0]["profile"]])
        kept.append(cand[(r >= 10.0) & (r <= f) & (z > 10.0) & (z < 0.9 * length)])
        pvs.Delete(tv)
        pvs.Delete(producer)
    return np.concatenate(kept)[:count]


def read_end_points(path):
    """The bench's --out of the frame bench: {run: {seed index: (x, y, z)}}, ids i - N."""
    runs = {}
    with open(path) as f:
        for line in f:
            run, pid, x, y, z = line.split()
            runs.setdefault(run, {})[int(pid)] = np.array([float(x), float(y), float(z)])
    return runs


def end_point_errors(ends, reference):
    """The distance of each reference particle's end point to its end point in `ends` (both
    {id: xyz}); NaN where `ends` lost it (or holds a non-finite point). Ids in `ends` but not in
    the reference are ignored."""
    err = {}
    for pid, ref in reference.items():
        p = ends.get(pid)
        e = float(np.linalg.norm(p - ref)) if p is not None else float("nan")
        err[pid] = e if math.isfinite(e) else float("nan")
    return err


def error_stats(err):
    """Median, 95th percentile and largest error; the lost particles (NaN) counted as infinite
    in the percentiles (a particle that leaves the grid has no end point): `lost`."""
    values = np.array(sorted(err.values()), dtype=float)
    lost = int(np.count_nonzero(~np.isfinite(values)))
    values = np.where(np.isfinite(values), values, np.inf)
    if values.size == 0:
        return {"median_m": float("nan"), "p95_m": float("nan"), "max_m": float("nan"),
                "compared": 0, "lost": 0}
    values.sort()
    p95 = values[min(values.size - 1, int(math.ceil(0.95 * values.size)) - 1)]
    return {"median_m": float(values[(values.size - 1) // 2]), "p95_m": float(p95),
            "max_m": float(values[-1]), "compared": int(values.size), "lost": lost}


def bench_frames(cli, scene_file, seeds_file, frames, error_seeds, error_time, threads, out):
    """Our frame loop (twisterforge bench --frames): {mode: its key=value line}."""
    cmd = [cli, "bench", "--frames", str(max(1, frames - 1)), "--scene", scene_file,
           "--swirl", "scene", "--seeds", seeds_file, "--error-particles", str(error_seeds),
           "--error-time", repr(error_time), "--threads", str(threads), "--out", out]
    env = dict(os.environ)
    env.setdefault("OMP_WAIT_POLICY", "passive")
    res = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if res.returncode != 0:
        raise SystemExit("peer_compare: %s failed:\n%s" % (" ".join(cmd), res.stderr))
    lines = {}
    for line in res.stdout.splitlines():
        if line.startswith("bench_frames "):
            kv = dict(f.split("=", 1) for f in line.split()[1:] if "=" in f)
            lines[kv["mode"]] = kv
    return lines


def paraview_route(a, scene, scene_s, seeds, lo, hi):
    """Tornado Velocity on a grid, resampled at every time it announces, and ParaView's
    Particle Tracer (its defaults: RK4, half an interval a step) over it, frame by frame.
    Returns the per-frame times and {seed index: end point}."""
    interval = scene["time"]["frame_interval"]
    h = max(hi[c] - lo[c] for c in range(3)) / (a.grid - 1)
    dims = [int(math.ceil((hi[c] - lo[c]) / h)) + 1 for c in range(3)]
    img = vtkImageData()
    img.SetDimensions(*dims)
    img.SetOrigin(*lo)
    img.SetSpacing(h, h, h)
    producer = TrivialProducer()
    producer.GetClientSideObject().SetOutput(img)
    tv = globals()["TornadoVelocity"](Input=producer)
    tv.SceneFile = scene_s
    seeds_producer = TrivialProducer()
    seeds_producer.GetClientSideObject().SetOutput(polydata(seeds))
    pt = pvs.ParticleTracer(Input=tv, SeedSource=seeds_producer)
    pt.SelectInputVectors = ["POINTS", "Velocity"]
    pt.StaticSeeds = 1
    pt.MeshOverTime = "Static"
    pt.ComputeVorticity = 0
    # The resampling's share of each frame: Tornado Velocity's executions, timed by observers.
    sampling = {"count": 0, "wall": 0.0, "cpu": 0.0, "t0": 0.0, "c0": 0.0}

    def started(obj, event):
        sampling["t0"], sampling["c0"] = time.perf_counter(), time.process_time()

    def ended(obj, event):
        sampling["count"] += 1
        sampling["wall"] += time.perf_counter() - sampling["t0"]
        sampling["cpu"] += time.process_time() - sampling["c0"]

    algorithm = tv.GetClientSideObject()
    algorithm.AddObserver("StartEvent", started)
    algorithm.AddObserver("EndEvent", ended)
    frames = []
    for k in range(a.frames + 1):
        before = dict(sampling)
        t0, c0 = time.perf_counter(), time.process_time()
        pt.UpdatePipeline(k * interval)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        frames.append({"frame": k, "wall_s": wall, "cpu_s": cpu,
                       "resamplings": sampling["count"] - before["count"],
                       "sampling_wall_s": sampling["wall"] - before["wall"],
                       "sampling_cpu_s": sampling["cpu"] - before["cpu"]})
        print("  ParaView frame %2d (t = %.3f s): %.3f s (%.3f s CPU), %d resampling(s) %.3f s"
              % (k, k * interval, wall, cpu, frames[-1]["resamplings"],
                 frames[-1]["sampling_wall_s"]), flush=True)
    out = dsa.WrapDataObject(pt.GetClientSideObject().GetOutputDataObject(0))
    ends = {}
    if out.GetNumberOfPoints():
        name = "InjectedPointId" if "InjectedPointId" in out.PointData.keys() else "ParticleId"
        ids = np.asarray(out.PointData[name]).astype(int)
        pts = np.asarray(out.Points)
        for j, i in enumerate(ids):
            ends[int(i)] = np.array(pts[j], dtype=float)
    memory = img.GetNumberOfPoints() * 7 * 8  # Velocity, Speed, StreamFunction, r, z: doubles
    for proxy in (pt, seeds_producer, tv, producer):
        pvs.Delete(proxy)
    return frames, ends, dims, h, memory


def moving_case(a):
    """The moving core, per frame (the docstring's second part)."""
    vtkSMPTools.Initialize(a.threads)
    work = tempfile.mkdtemp(prefix="tf-peer-")
    rng = random.Random(7)
    LoadPlugin(a.plugin, remote=False, ns=globals())
    scene, scene_file = edit_scene(a.scene, a.swirl, work, "moving.json",
                                   frames=a.frames + 2)
    interval = scene["time"]["frame_interval"]
    horizon = a.frames * interval
    _, scene_s = edit_scene(a.scene, a.swirl, work, "moving_sub.json", a.substeps,
                            frames=a.substeps * (a.frames + 2))
    if not scene["core"].get("self_advection", True) and not any(scene["core"].get("wind", [])):
        print("peer_compare: warning: this scene's core does not move", flush=True)
    # The box: the funnel around the core at the first and the last frame.
    cores = core_points(scene_file, [0.0, horizon])
    rmax = max(r for k in scene["funnel"]["keyframes"] for (_, r) in k["profile"])
    lo = np.min([c.min(axis=0) for c in cores], axis=0) - 1.3 * rmax
    hi = np.max([c.max(axis=0) for c in cores], axis=0) + 1.3 * rmax
    lo[2] = 0.0
    seeds = tube_seeds(scene, scene_file, lo, hi, a.seeds, rng)
    n = len(seeds)
    seeds_file = os.path.join(work, "seeds.txt")
    np.savetxt(seeds_file, seeds, fmt="%.17g")
    error_seeds = min(a.error_seeds, n)
    print("peer_compare --moving-core: %d seeds (%d checked), %d frames of %g s (%g s), swirl "
          "%s, %d threads (VTK SMP %s), load average %s"
          % (n, error_seeds, a.frames, interval, horizon, a.swirl, a.threads,
             vtkSMPTools.GetBackend(), " ".join("%.2f" % v for v in os.getloadavg())),
          flush=True)

    # Our frame loop, and the reference (the bench's: 1/16 ms RK2 steps through a snapshot
    # every 1/8 ms), on the same seeds.
    t0 = time.perf_counter()
    ends_file = os.path.join(work, "ends.txt")
    ours = bench_frames(a.cli, scene_file, seeds_file, a.frames, error_seeds, horizon,
                        a.threads, ends_file)
    runs = {run: {pid + n: p for pid, p in pts.items()}
            for run, pts in read_end_points(ends_file).items()}
    reference = runs["reference"]
    print("  our frame loop and the reference: %.1f s" % (time.perf_counter() - t0), flush=True)
    report = {"case": "moving_core", "seeds": n, "error_seeds": len(reference),
              "frames": a.frames, "frame_interval_s": interval, "horizon_s": horizon,
              "swirl": a.swirl, "threads": a.threads, "smp_backend": vtkSMPTools.GetBackend(),
              "substeps": a.substeps, "grid": a.grid, "results": {}}
    for mode in ("adaptive", "fixed"):
        kv = ours[mode]
        report["results"]["TwisterForge " + mode] = {
            "frame_ms": float(kv["frame_ms"]), "frame_min_ms": float(kv["frame_min_ms"]),
            "cpu_ms_per_frame": float(kv["cpu_ms_per_frame"]),
            "substeps_mean": float(kv["substeps_mean"]),
            "error": error_stats(end_point_errors(runs[mode], reference)),
            "bench_error_p95_m": float(kv["particle_error_p95_m"])}
    if a.self_check:
        check_file = os.path.join(work, "ends_check.txt")
        bench_frames(a.cli, scene_file, seeds_file, 1, error_seeds, horizon, 1, check_file)
        again = {pid + n: p for pid, p in read_end_points(check_file)["reference"].items()}
        report["reference_self_error"] = error_stats(end_point_errors(again, reference))

    # ParaView's route.
    frames, pv_ends, dims, h, memory = paraview_route(a, scene, scene_s, seeds, lo, hi)
    timed = frames[2:] if len(frames) > 2 else frames[1:]
    pv = {"frame_ms": 1e3 * float(np.median([f["wall_s"] for f in timed])),
          "frame_min_ms": 1e3 * min(f["wall_s"] for f in timed),
          "cpu_ms_per_frame": 1e3 * float(np.median([f["cpu_s"] for f in timed])),
          "sampling_ms": 1e3 * float(np.median([f["sampling_wall_s"] for f in timed])),
          "sampling_cpu_ms": 1e3 * float(np.median([f["sampling_cpu_s"] for f in timed])),
          "resamplings_per_frame": float(np.median([f["resamplings"] for f in timed])),
          "grid_dims": dims, "grid_spacing_m": h, "grid_points": int(np.prod(dims)),
          "grid_bytes": memory, "frames": frames,
          "error": error_stats(end_point_errors(pv_ends, reference))}
    pv["tracer_ms"] = pv["frame_ms"] - pv["sampling_ms"]
    report["results"]["ParaView"] = pv
    report["load_average"] = os.getloadavg()

    print("\nParaView's route: Tornado Velocity on a %d x %d x %d image (cells %.3g m, %.3g "
          "GB of arrays a time step), %d resampling(s) a frame, Particle Tracer (RK4)"
          % (dims[0], dims[1], dims[2], h, memory / 1e9, pv["resamplings_per_frame"]))
    print("%-22s %10s %10s %9s %12s %12s %12s %6s" % ("", "frame ms", "CPU ms", "PV / it",
                                                    "err median", "err p95", "err max", "lost"))
    for name, r in report["results"].items():
        e = r["error"]
        r["paraview_over_this"] = pv["frame_ms"] / r["frame_ms"]
        r["paraview_over_this_cpu"] = pv["cpu_ms_per_frame"] / r["cpu_ms_per_frame"]
        print("%-22s %10.1f %10.1f %9.1f %10.3g m %10.3g m %10.3g m %6d"
              % (name, r["frame_ms"], r["cpu_ms_per_frame"], r["paraview_over_this"],
                 e["median_m"], e["p95_m"], e["max_m"], e["lost"]))
    print("(ParaView's frame: %.1f ms resampling + %.1f ms tracer; errors: end-point distance "
          "after %g s to the reference (1/16 ms steps, 1/8 ms snapshots) over %d seeds, lost ones "
          "counted infinite)"
          % (pv["sampling_ms"], pv["tracer_ms"], horizon, len(reference)))
    if "reference_self_error" in report:
        print("reference against itself (1 thread): max %.3g m"
              % report["reference_self_error"]["max_m"])
    if a.json:
        with open(a.json, "w") as f:
            json.dump(report, f, indent=1)
    import shutil
    shutil.rmtree(work, ignore_errors=True)
    return report


def main():
    a = parse()
    if a.moving_core:
        moving_case(a)
    else:
        static_case(a)


if __name__ == "__main__":
    main()
