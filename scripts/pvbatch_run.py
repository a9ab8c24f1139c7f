"""Runs a TwisterForge scene on ParaView's distributed engine and writes the parallel series.

    mpirun -np N pvbatch scripts/pvbatch_run.py --scene SCENE.json --out DIR
        [--plugin TwisterForge.so] [--frames K] [--ports core,particles,funnel] [--no-write]

(add --allow-run-as-root --oversubscribe to mpirun where needed; plain pvpython runs it on one
process). Every rank computes the same core and advects its share of the particles
(Documentation/parallel.md). Writes, for every frame k and every port listed,
DIR/<port>_kkkk.pvtp (one .vtp piece per rank, next to it; density: .pvti, the grid summed over
the ranks in rank 0's piece) and DIR/tornado.pvd, the time
series ParaView opens as one dataset (part i = the i-th port listed), then prints one line:

    pvbatch_run: ranks N frames K particles P wall W s (S s/frame)

W is the wall time of the whole run (simulation and writing; the plug-in's loading excluded)
and P the particles at the last frame, merged over the ranks. --no-write updates the Tornado
frame by frame and writes nothing (a benchmark of the simulation itself).
"""
import argparse
import os
import sys
import time

PORTS = {"core": 0, "particles": 1, "funnel": 2, "glyphs": 3, "density": 8}
# The Density (port 8) is an image: written as DIR/density_kkkk.pvti, the ranks' grids summed
# into piece 0 (Documentation/parallel.md, "The Density port").
IMAGE_PORTS = {"density"}


def default_plugin():
    here = os.path.dirname(os.path.abspath(__file__))
    return os.environ.get("TWISTERFORGE_PLUGIN", os.path.join(
        here, "..", "build", "lib", "paraview-plugins", "TwisterForge", "TwisterForge.so"))


def fail(message):
    """An error: exit 1 (mpirun then stops the other ranks), no collection written."""
    print("pvbatch_run: error: " + message, file=sys.stderr, flush=True)
    sys.exit(1)


def write_collection(path, entries):
    """entries: (time, part, file) in order."""
    with open(path + ".tmp", "w") as f:
        f.write('<?xml version="1.0"?>\n'
                '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
                '  <Collection>\n')
        for t, part, name in entries:
            f.write('    <DataSet timestep="%.17g" group="" part="%d" file="%s"/>\n'
                    % (t, part, name))
        f.write('  </Collection>\n</VTKFile>\n')
    os.replace(path + ".tmp", path)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scene", required=True, help="scene file (JSON)")
    parser.add_argument("--out", required=True, help="output folder (created)")
    parser.add_argument("--plugin", default=default_plugin(), help="TwisterForge.so")
    parser.add_argument("--frames", type=int, default=0,
                        help="frames to write (default: all of the scene's)")
    parser.add_argument("--ports", default="core,particles,funnel",
                        help="outputs to write, comma-separated, of " + ",".join(PORTS))
    parser.add_argument("--no-write", action="store_true",
                        help="simulate every frame, write nothing (benchmarks)")
    args = parser.parse_args(argv)
    ports = [p for p in args.ports.split(",") if p]
    for p in ports:
        if p not in PORTS:
            parser.error("--ports: unknown output %r (one of %s)" % (p, ", ".join(PORTS)))
    if not os.path.isfile(args.scene):
        parser.error("--scene: no such file: " + args.scene)

    from paraview import servermanager
    from paraview.simple import LoadPlugin, OutputPort
    # On the server: every rank of pvbatch (in pvpython, the builtin session).
    LoadPlugin(args.plugin, remote=True, ns=globals())
    ranks = servermanager.ActiveConnection.GetNumberOfDataPartitions()

    tornado = Tornado(SceneFile=os.path.abspath(args.scene))  # noqa: F821 (from the plug-in)
    tornado.UpdatePipelineInformation()
    times = list(tornado.TimestepValues)
    if not times:
        tornado.UpdatePipeline()  # reports the scene's error (vtkErrorMacro, naming the key)
        fail("the scene could not be used (the Tornado's error is above)")
    if args.frames > 0:
        times = times[:args.frames]
    os.makedirs(args.out, exist_ok=True)

    start = time.perf_counter()
    entries = []
    writers = {}
    for name in ports:
        if name in IMAGE_PORTS:
            writers[name] = servermanager.writers.XMLPImageDataWriter(
                Input=OutputPort(tornado, PORTS[name]), DataMode="Binary")
        else:
            writers[name] = servermanager.writers.XMLPPolyDataWriter(
                Input=OutputPort(tornado, PORTS[name]), DataMode="Binary",
                GhostLevel=0)  # no ghost points (the same request as UpdatePipeline's)
    for k, t in enumerate(times):
        tornado.UpdatePipeline(t)  # all outputs at once; the writers below reuse them
        if tornado.GetDataInformation(0).GetNumberOfPoints() == 0:
            fail("frame %d (t = %g s) failed (the Tornado's error is above)" % (k, t))
        if args.no_write:
            continue
        for part, name in enumerate(ports):
            fname = "%s_%04d.%s" % (name, k, "pvti" if name in IMAGE_PORTS else "pvtp")
            writer = writers[name]
            writer.FileName = os.path.join(os.path.abspath(args.out), fname)
            writer.UpdatePipeline(t)
            entries.append((t, part, fname))
    wall = time.perf_counter() - start
    if not args.no_write:
        write_collection(os.path.join(args.out, "tornado.pvd"), entries)

    count = -1
    if "particles" in ports:  # the last frame's, merged over the ranks
        particles = OutputPort(tornado, 1)
        particles.UpdatePipeline(times[-1])
        count = particles.GetDataInformation().GetNumberOfPoints()
    print("pvbatch_run: ranks %d frames %d particles %d wall %.3f s (%.4f s/frame)"
          % (ranks, len(times), count, wall, wall / len(times)), flush=True)


if __name__ == "__main__":
    # A successful run returns from the script (pvbatch then ends every rank cleanly); an
    # error exits non-zero (status 2 for usage, 1 otherwise) and mpirun stops the other ranks.
    main(sys.argv[1:])
