"""The Tornado source on ParaView's distributed engine (Documentation/parallel.md).

  TestTornadoParallel.py series   a small scene (600 particles, 6 frames) through
                                  scripts/pvbatch_run.py, on 2 ranks
                                  (MPIEXEC -np 2 PVBATCH) and serially (pvpython):
                                  - the merged particles equal the serial ones: the same
                                    ParticleIds, bitwise the same positions and arrays;
                                  - each rank's particles are its own (ParticleId mod 2 = rank)
                                    and number within one of total/2;
                                  - the core: the polyline in piece 0 only, bitwise the serial
                                    one;
                                  - Funnel and Glyphs in piece 0 only, equal to the serial ones:
                                    no duplicates in any merged output;
                                  - tornado.pvd opens in pvpython as one time series (the
                                    scene's times, the serial point counts per time).
  TestTornadoParallel.py cap      a scene whose cap binds (250 particles, 3 a step, lifetime
                                  0.15 s, "core" seeding): on 2 ranks the merged set is the
                                  serial set (the cap's "oldest go first" over both ranks).
  TestTornadoParallel.py velocity ParallelPieces.py on 2 ranks, in the pipeline: every
                                  rank's Core piece carries the field data (Scene, Circulation,
                                  CoreRadius, Time, CorePoints) and the same core, bitwise;
                                  Tornado Velocity on the distributed Particles (each rank
                                  samples its own points with the core its Core piece carries)
                                  gives back the particles' own Velocity.
  TestTornadoParallel.py abort    ParallelAbort.py on 2 ranks and on one: an abort asked for on
                                  rank 0 stops every rank at the same substep (no hang), the
                                  next update resumes; a time budget stops every rank after each
                                  frame together; the merged particles equal one rank's, bitwise.
  TestTornadoParallel.py density  the Density on 2 ranks: the ranks' grids summed into piece 0
                                  (resolution³ points written in all), bitwise the one-process
                                  run's grid, its integral the merged particle count of each
                                  kind within 1 %.
  TestTornadoParallel.py bad_scene a scene out of range on 2 ranks: pvbatch_run exits 1, the
                                  message names the key, no tornado.pvd is written.
  TestTornadoParallel.py streamed pieces 0..2 of 3 asked for in one pvpython process (no MPI
                                  ranks to sum with): their union is the whole run's particles;
                                  Core, Funnel, Glyphs, Profile in piece 0 only, the Core's field
                                  data (Scene, CorePoints) in every piece.

Environment (Testing/Python/CMakeLists.txt): MPIEXEC, PVBATCH, and tftest's.
"""
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import tftest  # noqa: E402
from tftest import check  # noqa: E402

import numpy  # noqa: E402

RANKS = 2
MPIEXEC = os.environ.get("MPIEXEC", "mpirun")
PVBATCH = os.environ.get("PVBATCH", "pvbatch")
PVPYTHON = os.environ.get("PVPYTHON", "/usr/bin/pvpython")
RUNNER = os.path.join(tftest.SOURCE_DIR, "scripts", "pvbatch_run.py")
PORTS = "core,particles,funnel,glyphs"
MPI = [MPIEXEC, "--allow-run-as-root", "--oversubscribe", "-np", str(RANKS)]


def run(command, expect=0):
    print("$ " + " ".join(command), flush=True)
    # pvpython is an MPI singleton: its OMPI_/PMIX_ variables would make the child mpirun
    # (and the child pvpython) think they run inside it.
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("OMPI_", "PMIX_", "OPAL_", "ORTE_"))}
    env.update(TWISTERFORGE_PLUGIN=tftest.PLUGIN, OMP_NUM_THREADS="1")
    result = subprocess.run(command, capture_output=True, text=True, timeout=170, env=env)
    print(result.stdout.rstrip())
    if result.returncode != 0 or "ERROR" in result.stderr:
        print(result.stderr.rstrip())
    check(result.returncode == expect, "%s exits %d (got %d)" % (command[0], expect, result.returncode))
    if expect == 0:
        check("ERROR" not in result.stderr, "no VTK error on stderr")
    return result


def run_scene(name, changes, ports=PORTS):
    scene = tftest.derived_scene(name + ".json", changes)
    serial = os.path.join(tftest.OUTPUT_DIR, name + "-serial")
    parallel = os.path.join(tftest.OUTPUT_DIR, name + "-parallel")
    for d in (serial, parallel):
        shutil.rmtree(d, ignore_errors=True)
    run([PVPYTHON, RUNNER, "--scene", scene, "--out", serial, "--ports", ports])
    run(MPI + [PVBATCH, RUNNER, "--scene", scene, "--out", parallel, "--ports", ports])
    return serial, parallel


def read_vtp(path):
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


def pieces(pvtp, count=1):
    """The polydata of pieces 0..count-1 of a .pvtp (the writer names piece p's file
    NAME_p.vtp and leaves out an empty piece: an empty polydata stands for it)."""
    from vtkmodules.vtkCommonDataModel import vtkPolyData
    root = ElementTree.parse(pvtp).getroot()
    folder = os.path.dirname(pvtp)
    found = {}
    for p in root.iter("Piece"):
        number = int(re.search(r"_(\d+)\.vtp$", p.get("Source")).group(1))
        check(number < count, "%s: piece %d of %d" % (pvtp, number, count))
        found[number] = read_vtp(os.path.join(folder, p.get("Source")))
    return [found.get(k, vtkPolyData()) for k in range(count)]


def frames_of(folder):
    return sorted(f for f in os.listdir(folder) if f.startswith("particles_") and f.endswith(".pvtp"))


def arrays(polydata):
    pd = polydata.GetPointData()
    return {pd.GetArrayName(i): tftest.array_of(pd, pd.GetArrayName(i))
            for i in range(pd.GetNumberOfArrays())}


def ids_of(polydata):
    ids = tftest.array_of(polydata.GetPointData(), "ParticleId")
    return numpy.zeros(0, numpy.int64) if ids is None else ids.astype(numpy.int64)


def compare_particles(serial, parallel, frame, require_balance=True):
    """Merged parallel particles vs the serial ones at one frame. Returns the serial count."""
    ref = pieces(os.path.join(serial, frame))[0]
    par = pieces(os.path.join(parallel, frame), RANKS)
    ref_ids = ids_of(ref)
    total = len(ref_ids)
    merged_ids, merged_points, merged_arrays = [], [], {}
    for rank, piece in enumerate(par):
        ids = ids_of(piece)
        check(numpy.all(ids % RANKS == rank),
              "%s: rank %d holds only its own particles (ParticleId mod %d = %d)"
              % (frame, rank, RANKS, rank))
        if require_balance:
            check(abs(len(ids) - total / RANKS) <= 1,
                  "%s: rank %d has %d particles, within one of %d/%d"
                  % (frame, rank, len(ids), total, RANKS))
        merged_ids.append(ids)
        merged_points.append(tftest.points_of(piece))
        for name, values in arrays(piece).items():
            merged_arrays.setdefault(name, []).append(values)
    ids = numpy.concatenate(merged_ids)
    check(len(numpy.unique(ids)) == len(ids), "%s: no duplicate ParticleId in the merged set" % frame)
    check(numpy.array_equal(numpy.sort(ids), numpy.sort(ref_ids)),
          "%s: merged ParticleIds == serial ParticleIds (%d vs %d particles)"
          % (frame, len(ids), total))
    if len(ids) != total or total == 0:
        return total
    order = numpy.argsort(ids)
    ref_order = numpy.argsort(ref_ids)
    points = numpy.concatenate(merged_points)[order]
    ref_points = tftest.points_of(ref)[ref_order]
    diff = float(numpy.max(numpy.abs(points - ref_points)))
    check(diff == 0.0, "%s: positions bitwise equal to the serial run's (max |diff| %.3g m)"
          % (frame, diff))
    for name, ref_values in arrays(ref).items():
        values = numpy.concatenate(merged_arrays.get(name, [numpy.zeros(0)]))
        check(len(values) == len(ref_values) and
              numpy.array_equal(values[order], ref_values[ref_order]),
              "%s: array %s bitwise equal to the serial run's" % (frame, name))
    return total


def check_core(serial, parallel, frame):
    """The written Core: the polyline in piece 0 only (the writer leaves out the other,
    empty, pieces; what they carry in the pipeline is checked by ParallelPieces.py)."""
    ref = pieces(os.path.join(serial, frame))[0]
    par = pieces(os.path.join(parallel, frame), RANKS)
    check(numpy.array_equal(tftest.points_of(par[0]), tftest.points_of(ref)) and
          par[0].GetNumberOfCells() == 1,
          "%s: piece 0 has the serial core polyline, bitwise" % frame)
    check(tftest.field_value(par[0], "Time") == tftest.field_value(ref, "Time"),
          "%s: piece 0's Core Time is the serial one" % frame)
    for rank in range(1, RANKS):
        check(par[rank].GetNumberOfPoints() == 0,
              "%s: rank %d's Core adds no geometry (piece 0 holds it)" % (frame, rank))


def check_first_piece_only(serial, parallel, frame):
    ref = pieces(os.path.join(serial, frame))[0]
    par = pieces(os.path.join(parallel, frame), RANKS)
    check(ref.GetNumberOfPoints() > 0, "%s: the serial output is not empty" % frame)
    check(numpy.array_equal(tftest.points_of(par[0]), tftest.points_of(ref)) and
          par[0].GetNumberOfCells() == ref.GetNumberOfCells(),
          "%s: piece 0 equals the serial output (%d points)" % (frame, ref.GetNumberOfPoints()))
    for rank in range(1, len(par)):
        check(par[rank].GetNumberOfPoints() == 0,
              "%s: rank %d adds nothing (%d points): no duplicates in the merge"
              % (frame, rank, par[rank].GetNumberOfPoints()))


def check_series(serial, parallel, expected_times):
    """tornado.pvd as one time series in pvpython: the times, the merged counts per part."""
    from paraview.simple import PVDReader
    from paraview import servermanager
    reader = PVDReader(FileName=os.path.join(parallel, "tornado.pvd"))
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues)
    check(len(times) == len(expected_times) and
          all(abs(a - b) <= 1e-12 for a, b in zip(times, expected_times)),
          "tornado.pvd: one time series of %d steps at the scene's times (got %s)"
          % (len(expected_times), times))
    for k, t in enumerate(times):
        reader.UpdatePipeline(t)
        data = servermanager.Fetch(reader)
        counts = []
        for part in range(data.GetNumberOfBlocks()):
            block = data.GetBlock(part)
            counts.append(block.GetNumberOfPoints() if block is not None else -1)
        expected = [pieces(os.path.join(serial, "%s_%04d.pvtp" % (name, k)))[0].GetNumberOfPoints()
                    for name in PORTS.split(",")]
        check(counts == expected, "tornado.pvd at t = %g: merged point counts per part %s == "
              "serial %s" % (t, counts, expected))


def series():
    frames, interval = 6, 0.04
    serial, parallel = run_scene("series", {"time.frames": frames, "time.frame_interval": interval,
                                            "particles.per_step": 3})
    names = frames_of(parallel)
    check(len(names) == frames, "%d particle frames written (got %d)" % (frames, len(names)))
    for k, frame in enumerate(names):
        total = compare_particles(serial, parallel, frame)
        if k == frames - 1:
            check(total == 3 * 40 * (frames - 1),
                  "the last frame has all %d particles seeded (got %d)"
                  % (3 * 40 * (frames - 1), total))
        check_core(serial, parallel, frame.replace("particles_", "core_"))
        for port in ("funnel", "glyphs"):
            check_first_piece_only(serial, parallel, frame.replace("particles_", port + "_"))
    check_series(serial, parallel, [k * interval for k in range(frames)])


def cap():
    cap_, per_step = 251, 3
    serial, parallel = run_scene("cap", {"time.frames": 6, "particles.per_step": per_step,
                                         "particles.max": cap_, "particles.lifetime": 0.15,
                                         "particles.emit": "core"})
    # 120 and 240 particles at frames 1 and 2 (40 steps a frame); the cap binds from frame 3 on.
    for k, frame in enumerate(frames_of(parallel)):
        total = compare_particles(serial, parallel, frame)
        expected = min(cap_, k * 40 * per_step)
        check(total == expected, "%s: %d particles (cap %d), expected %d"
              % (frame, total, cap_, expected))


def read_image_pieces(pvti):
    """The whole image of a .pvti (the reader assembles its pieces) and the number of points
    in its pieces' files together (an empty piece may be left out)."""
    from vtkmodules.vtkIOXML import vtkXMLImageDataReader, vtkXMLPImageDataReader
    reader = vtkXMLPImageDataReader()
    reader.SetFileName(pvti)
    reader.Update()
    points = 0
    folder = os.path.dirname(pvti)
    for p in ElementTree.parse(pvti).getroot().iter("Piece"):
        piece = vtkXMLImageDataReader()
        piece.SetFileName(os.path.join(folder, p.get("Source")))
        piece.Update()
        points += piece.GetOutput().GetNumberOfPoints()
    return reader.GetOutput(), points


def density():
    """The Density on 2 ranks (Documentation/parallel.md, "The Density port"): each rank splats
    its own particles and the integer grids are summed over the ranks into piece 0, so that
      - the written pieces hold resolution³ points together (piece 0 the whole grid, rank 1
        nothing: no point twice in a merge or a parallel volume rendering);
      - the grid equals the one-process run's (pvpython) bit for bit, every array;
      - its integral (Σ value × voxel volume) of each kind is the number of particles of that
        kind in the merged Particles of both ranks (counted by Kind), within 1 %.
    pvbatch_run.py updates the Tornado, then each writer: rank 1's empty Density piece makes
    the pipeline re-execute the source on rank 1 alone, the case that deadlocked a sum made
    in every execution; the test's timeout catches a hang."""
    resolution, frames = 32, 4
    serial, parallel = run_scene("density", {
        "time.frames": frames, "particles.per_step": 6, "particles.condensation_per_step": 9,
        "particles.density_resolution": resolution}, ports="particles,density")
    for k in range(frames):
        name = "density_%04d.pvti" % k
        if not check(os.path.isfile(os.path.join(parallel, name)) and
                     os.path.isfile(os.path.join(serial, name)), "%s written by both runs" % name):
            continue
        ref, _ = read_image_pieces(os.path.join(serial, name))
        par, written = read_image_pieces(os.path.join(parallel, name))
        check(written == resolution ** 3,
              "%s: the ranks' pieces hold %d points together, the grid's %d (piece 0 only)"
              % (name, written, resolution ** 3))
        check(par.GetDimensions() == ref.GetDimensions() and
              par.GetSpacing() == ref.GetSpacing() and par.GetOrigin() == ref.GetOrigin(),
              "%s: the grid's geometry is the serial one" % name)
        particles = pieces(os.path.join(parallel, "particles_%04d.pvtp" % k), RANKS)
        kinds = [tftest.array_of(p.GetPointData(), "Kind") for p in particles]
        kind = numpy.concatenate([a for a in kinds if a is not None] + [numpy.zeros(0)])
        voxel = float(numpy.prod(par.GetSpacing()))
        for array, code in (("DustDensity", 0), ("CondensationDensity", 1)):
            a, b = (tftest.array_of(par.GetPointData(), array),
                    tftest.array_of(ref.GetPointData(), array))
            if not check(a is not None and b is not None, "%s: %s in both runs" % (name, array)):
                continue
            check(numpy.array_equal(a, b), "%s: %s bitwise the one-process run's" % (name, array))
            integral = float(numpy.sum(a)) * voxel
            count = int(numpy.sum(kind == code))
            print("%s: %s integral %.3f, merged particles of kind %d: %d"
                  % (name, array, integral, code, count), flush=True)
            check(abs(integral - count) <= 0.01 * count + 1e-9,
                  "%s: the %s integral %.3f is the %d particles of both ranks within 1 %%"
                  % (name, array, integral, count))
            if k == frames - 1:
                check(count > 100, "%s: %d particles of kind %d to splat" % (name, count, code))


def velocity():
    scene = tftest.derived_scene("velocity.json", {"time.frames": 3, "particles.per_step": 5})
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "ParallelPieces.py")
    result = run(MPI + [PVBATCH, script, scene])
    check("pieces: ok" in result.stdout, "every rank's Core carries the same core and field "
          "data; Tornado Velocity on the distributed particles reproduces their Velocity")


def abort():
    """ParallelAbort.py on 2 ranks and on one (pvpython): an abort on rank 0 stops both ranks
    together and the update after it resumes; a time budget stops both after each frame; the
    merged particles equal the one-rank run's, bitwise."""
    scene = tftest.derived_scene("abort.json", {"core.segments": 32, "particles.per_step": 20})
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "ParallelAbort.py")
    os.makedirs(tftest.OUTPUT_DIR, exist_ok=True)
    one = os.path.join(tftest.OUTPUT_DIR, "abort-1.npz")
    two = os.path.join(tftest.OUTPUT_DIR, "abort-2.npz")
    for path in (one, two):
        if os.path.exists(path):
            os.remove(path)
    for command, out in (([PVPYTHON], one), (MPI + [PVBATCH], two)):
        result = run(command + [script, scene, out])
        check("abort: ok" in result.stdout, "%s: abort and budget on every rank" % command[0])
    if os.path.exists(one) and os.path.exists(two):
        a, b = numpy.load(one), numpy.load(two)
        for key in ("ids", "points", "budget_ids", "budget_points"):
            check(a[key].shape == b[key].shape and numpy.array_equal(a[key], b[key]),
                  "2 ranks' %s equal one rank's, bitwise" % key)
        check(len(a["ids"]) > 0, "particles to compare")


def bad_scene():
    """A scene out of range on 2 ranks: exit 1, the error names the key, nothing is written."""
    scene = tftest.derived_scene("bad.json", {"core.circulation": -1e9})
    out = os.path.join(tftest.OUTPUT_DIR, "bad-parallel")
    shutil.rmtree(out, ignore_errors=True)
    result = run(MPI + [PVBATCH, RUNNER, "--scene", scene, "--out", out], expect=1)
    check("core.circulation" in result.stderr, "the error names core.circulation")
    check("pvbatch_run: error:" in result.stderr, "pvbatch_run reports the failure")
    check(not os.path.exists(os.path.join(out, "tornado.pvd")), "no tornado.pvd is written")


def streamed():
    """Pieces asked for in one process (no ranks to sum with: the source simulates every
    particle and keeps its share): the union of pieces 0..2 of 3 is the whole run."""
    from paraview.simple import OutputPort
    tftest.load_plugin(globals())
    scene = tftest.derived_scene("streamed.json", {"time.frames": 4, "particles.per_step": 5,
                                                   "particles.max": 401})
    tornado = Tornado(SceneFile=scene)  # noqa: F821 (from the plug-in)
    tornado.UpdatePipelineInformation()
    t = tornado.TimestepValues[-1]
    algorithm = tornado.GetClientSideObject()

    def piece(number, count):
        algorithm.UpdateTimeStep(t, number, count, 0)
        out = []
        for port in range(5):
            data = algorithm.GetOutputDataObject(port).NewInstance()
            data.DeepCopy(algorithm.GetOutputDataObject(port))
            out.append(data)
        return out

    whole = piece(0, 1)
    ref_ids = ids_of(whole[1])
    check(len(ref_ids) == 401, "the whole run holds the cap's 401 particles (got %d)" % len(ref_ids))
    ids, points = [], []
    for number in range(3):
        part = piece(number, 3)
        mine = ids_of(part[1])
        check(numpy.all(mine % 3 == number), "piece %d of 3 holds its own particles" % number)
        ids.append(mine)
        points.append(tftest.points_of(part[1]))
        core = part[0]
        check(core.GetFieldData().GetAbstractArray("Scene") is not None and
              core.GetFieldData().GetArray("CorePoints") is not None,
              "piece %d's Core carries Scene and CorePoints" % number)
        for port in (0, 2, 3):
            expected = whole[port].GetNumberOfPoints() if number == 0 else 0
            check(part[port].GetNumberOfPoints() == expected,
                  "piece %d, port %d: %d points (expected %d)"
                  % (number, port, part[port].GetNumberOfPoints(), expected))
        rows = part[4].GetNumberOfRows()
        check(rows == (whole[4].GetNumberOfRows() if number == 0 else 0),
              "piece %d's Profile has %d rows" % (number, rows))
    ids = numpy.concatenate(ids)
    order, ref_order = numpy.argsort(ids), numpy.argsort(ref_ids)
    check(numpy.array_equal(ids[order], ref_ids[ref_order]),
          "the union of the 3 pieces has the whole run's ParticleIds, once each")
    if len(ids) == len(ref_ids):
        check(numpy.array_equal(numpy.concatenate(points)[order],
                                tftest.points_of(whole[1])[ref_order]),
              "and its positions, bitwise")


if __name__ == "__main__":
    {"series": series, "cap": cap, "velocity": velocity, "streamed": streamed,
     "bad_scene": bad_scene, "abort": abort, "density": density}[sys.argv[1]]()
    tftest.finish()
