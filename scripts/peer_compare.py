#!/usr/bin/env pvpython
"""TwisterForge's particle advection against ParaView's own tracers on the same steady flow.

    pvpython scripts/peer_compare.py [--seeds N] [--steps K] [--dt DT] [--grid G]
                                     [--swirl local|biot_savart] [--threads T]
                                     [--refine R] [--scene SCENE.json] [--json OUT]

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
    p.add_argument("--seeds", type=int, default=20000)
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--dt", type=float, default=0.002)
    p.add_argument("--grid", type=int, default=64)
    p.add_argument("--swirl", choices=["local", "biot_savart"], default="biot_savart")
    p.add_argument("--threads", type=int, default=os.cpu_count())
    p.add_argument("--refine", type=int, default=16)
    p.add_argument("--scene", default=os.path.join(ROOT, "Data", "scenes", "default.json"))
    p.add_argument("--json", default="")
    p.add_argument("--plugin", default=os.path.join(BUILD, "lib", "paraview-plugins",
                                                    "TwisterForge", "TwisterForge.so"))
    p.add_argument("--cli", default=os.path.join(BUILD, "bin", "twisterforge"))
    return p.parse_args()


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


def main():
    a = parse()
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


if __name__ == "__main__":
    main()
