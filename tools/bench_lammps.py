#!/usr/bin/env python3
"""Side-by-side speed of hopperflow and LAMMPS on the same settled hopper (used by tools/bench).

For a scene, hopperflow fills and settles the hopper up to t_open and writes the state as VTK.
LAMMPS (pair gran/hooke/history, the same N, diameters, positions, k_n, k_t, damping, mu and dt;
walls by fix wall/gran/region, no cohesion since the style has none) then runs the discharge phase
from that state, and hopperflow runs the same phase (with cohesion). Both are timed serially over
the same number of steps after the gate opens; the two take turns, `runs` times, and the medians
are taken. With --tune, LAMMPS's deck is first tuned on the state (neighbour skin and rebuild
rule: tune()) and the fastest deck is timed. Both report how many particles left in the window.
"""
import json
import math
import os
import re
import statistics
import subprocess
import sys
import tempfile


def read_vtk(path):
    """Positions (m), radii (m) from a hopperflow VTK snapshot."""
    lines = open(path).read().split("\n")
    i = next(k for k, l in enumerate(lines) if l.startswith("POINTS"))
    n = int(lines[i].split()[1])
    pos = [tuple(map(float, lines[i + 1 + k].split())) for k in range(n)]
    j = next(k for k, l in enumerate(lines) if l.startswith("SCALARS radius"))
    rad = [float(lines[j + 2 + k]) for k in range(n)]
    return pos, rad


# The deck's tunable settings (tools/bench_lammps.py --tune searches them): the neighbour skin in
# D (None: the scene's) and how often a rebuild is considered (every N steps, rebuilt only if some
# atom moved half the skin).
DEFAULT_DECK = {"skin_D": None, "every": 1}


def lammps_input(scene, pos, rad, steps, workdir, deck=DEFAULT_DECK):
    dim = scene["dim"]
    D = scene["d_max"]
    B = scene["B"] * D
    alpha = math.radians(scene["alpha_deg"])
    rho = scene["rho"]
    kn = scene["k_n"]
    kt = scene["k_t"]
    mu = scene["mu"]
    mu_w = scene["mu_wall"]
    dt = scene["dt"]
    r_mean = 0.5 * scene["d_mean"]
    m_mean = rho * 4.0 / 3.0 * math.pi * r_mean ** 3
    # LAMMPS damps with m_eff * gamma_n; our c_n is a constant, so gamma_n = c_n / m_eff (mean).
    gamma_pp = scene["c_n"] / (0.5 * m_mean)
    gamma_pw = scene["c_n"] / m_mean
    H = max(p[2] for p in pos) + 10 * D
    top = 0.5 * B + H * math.tan(alpha) + 5 * D
    zlo = -60 * D
    up = "y" if dim == 2 else "z"
    data = os.path.join(workdir, "hopper.data")
    with open(data, "w") as f:
        f.write("hopperflow settled hopper\n\n%d atoms\n1 atom types\n\n" % len(pos))
        f.write("%.9g %.9g xlo xhi\n" % (-top, top))
        if dim == 2:
            f.write("%.9g %.9g ylo yhi\n-5e-5 5e-5 zlo zhi\n\nAtoms # sphere\n\n" % (zlo, H))
        else:
            W = scene["W"] * D
            f.write("0 %.9g ylo yhi\n%.9g %.9g zlo zhi\n\nAtoms # sphere\n\n" % (W, zlo, H))
        for k, (p, r) in enumerate(zip(pos, rad)):
            # LAMMPS (29 Sep 2021) sets the mass 4/3 pi r^3 density in 2D too: sphere masses, as ours.
            dens = rho
            x, y, z = (p[0], p[2], 0.0) if dim == 2 else p
            f.write("%d 1 %.9g %.9g %.9g %.9g %.9g\n" % (k + 1, 2 * r, dens, x, y, z))
    ca, sa = math.cos(alpha), math.sin(alpha)

    def pt(x, z):  # our (x, z) plane point in LAMMPS coordinates
        return "%.9g %.9g 0" % (x, z) if dim == 2 else "%.9g 0 %.9g" % (x, z)

    def nrm(x, z):
        return "%.9g %.9g 0" % (x, z) if dim == 2 else "%.9g 0 %.9g" % (x, z)

    cyl_axis = "z" if dim == 2 else "y"
    lines = [
        "units si", "atom_style sphere", "dimension %d" % dim, "boundary f f %s" % ("p" if dim == 2 else "f"),
        "comm_modify vel yes", "read_data %s" % data,
        "pair_style gran/hooke/history %.9g %.9g %.9g 0.0 %.9g 0" % (kn, kt, gamma_pp, mu),
        "pair_coeff * *",
        "neighbor %.9g bin" % ((deck["skin_D"] if deck["skin_D"] is not None else scene["skin"] / D) * D),
        "neigh_modify delay 0 every %d check yes" % deck["every"], "timestep %.9g" % dt,
        "fix integrate all nve/sphere",
        "fix grav all gravity 9.81 vector 0 %s" % ("-1 0" if dim == 2 else "0 -1"),
        # Wedge walls: half-planes through the orifice edges, cut at the orifice level. The cut is
        # an open face of the block (face 3 = ylo in 2D, 5 = zlo in 3D): closed, it would be a
        # floor across the orifice, which region intersect keeps wherever it lies inside the plane.
        "region above block INF INF 0 INF INF INF open 3" if dim == 2
        else "region above block INF INF INF INF 0 INF open 5",
        "region planeL plane %s %s side in" % (pt(-0.5 * B, 0), nrm(ca, sa)),
        "region planeR plane %s %s side in" % (pt(0.5 * B, 0), nrm(-ca, sa)),
        "region wallL intersect 2 planeL above side in",
        "region wallR intersect 2 planeR above side in",
    ]
    wall = "hooke/history %.9g %.9g %.9g 0.0 %.9g 0" % (kn, kt, gamma_pw, mu_w)
    lines += ["fix wL all wall/gran/region %s region wallL" % wall,
              "fix wR all wall/gran/region %s region wallR" % wall]
    if scene.get("vibrators", True):
        R, A, h = scene["R_vib"] * D, scene["A"] * D, scene["h"] * D
        for name, side in (("vibL", -1), ("vibR", 1)):
            wx = side * (0.5 * B + h * math.tan(alpha))
            cx, cz = wx + side * (R - A) * ca, h - (R - A) * sa
            if dim == 2:
                lines.append("region %s cylinder z %.9g %.9g %.9g INF INF side out" % (name, cx, cz, R))
            else:
                lines.append("region %s cylinder y %.9g %.9g %.9g INF INF side out" % (name, cx, cz, R))
            lines.append("fix %s all wall/gran/region %s region %s" % (name, wall, name))
    if dim == 2:
        lines.append("fix plane all enforce2d")
    else:
        lines.append("fix fb all wall/gran %s yplane 0 %.9g" % (wall, scene["W"] * D))
    # How many left through the orifice in the window (LAMMPS has no cohesion: it flows).
    below = ("region below block INF INF INF 0 INF INF" if dim == 2
             else "region below block INF INF INF INF INF 0")
    lines += ["thermo %d" % (10 * steps), "thermo_modify lost ignore", "run %d" % steps, below,
              "variable below equal count(all,below)", 'print "DISCHARGED ${below}"']
    path = os.path.join(workdir, "in.hopper")
    open(path, "w").write("\n".join(lines) + "\n")
    return path


def time_lammps(inp, workdir):
    out = subprocess.run(["lmp", "-in", inp, "-log", "none", "-nocite"], cwd=workdir,
                         capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError("LAMMPS failed:\n" + out.stdout[-2000:] + out.stderr[-2000:])
    m = re.search(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", out.stdout)
    if not m:
        raise RuntimeError("no loop time in LAMMPS output:\n" + out.stdout[-2000:])
    seconds, steps, atoms = float(m.group(1)), int(m.group(2)), int(m.group(3))
    d = re.search(r"^DISCHARGED (\d+)", out.stdout, re.M)
    return seconds * 1e9 / (steps * atoms), atoms, int(d.group(1)) if d else None


def time_ours(binary, scene_path, sets):
    out = subprocess.run([binary, "run", scene_path, "--quiet"] + sum((["--set", s] for s in sets), []),
                         capture_output=True, text=True, check=True)
    r = json.loads(out.stdout)
    return r["discharge_ns_per_particle_step"], r["discharged"]


def tune(scene, pos, rad, steps, work):
    """The fastest deck of the grid: skin 0.1-0.5 D, a rebuild considered every 1, 2 or 5 steps.
    One run each; the table goes to stderr."""
    best = None
    for skin in (0.1, 0.2, 0.3, 0.5):
        for every in (1, 2, 5):
            deck = {"skin_D": skin, "every": every}
            ns, _, out = time_lammps(lammps_input(scene, pos, rad, steps, work, deck), work)
            print("lammps tune %s: skin %.1f D, every %d: %.1f ns, discharged %s"
                  % (scene["name"] if "name" in scene else "", skin, every, ns, out), file=sys.stderr)
            if best is None or ns < best[0]:
                best = (ns, deck)
    return best[1]


def main():
    root, scene_path, runs, steps = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    tuned = "--tune" in sys.argv[5:]
    binary = os.path.join(root, "build", "hopperflow")
    doc = json.load(open(scene_path))
    with tempfile.TemporaryDirectory() as work:
        # The scene as hopperflow resolves it (defaults filled in), and its settled state at t_open.
        out = subprocess.run([binary, "run", scene_path, "--quiet", "--set", "t_end=%r" % (doc["t_open"] + doc["dt"]),
                              "--out", work, "--snapshots", "%r" % doc["t_open"]],
                             capture_output=True, text=True, check=True)
        scene = json.load(open(os.path.join(work, "result.json")))["scene"]
        vtk = [f for f in os.listdir(work) if f.endswith(".vtk")]
        pos, rad = read_vtk(os.path.join(work, sorted(vtk)[-1]))
        t_end = doc["t_open"] + steps * scene["dt"]
        deck = tune(scene, pos, rad, steps, work) if tuned else DEFAULT_DECK
        inp = lammps_input(scene, pos, rad, steps, work, deck)
        # Vibration starts after the window, so both codes see the vibrators at rest. The two
        # codes take turns, so that the machine's load changes touch both alike.
        ours, theirs, ours_out, theirs_out = [], [], [], []
        for _ in range(runs):
            ns, out = time_ours(binary, scene_path, ["t_end=%r" % t_end])
            ours.append(ns)
            ours_out.append(out)
            ns, _, out = time_lammps(inp, work)
            theirs.append(ns)
            theirs_out.append(out)
    o, t = statistics.median(ours), statistics.median(theirs)
    print(json.dumps({"scene": os.path.basename(scene_path), "dim": scene["dim"], "N": len(pos),
                      "steps": steps, "runs": runs, "lammps_deck": deck,
                      "hopperflow_ns_per_particle_step": ours, "lammps_ns_per_particle_step": theirs,
                      "hopperflow_discharged": ours_out, "lammps_discharged": theirs_out,
                      "hopperflow_median": o, "lammps_median": t, "ratio": o / t}))


if __name__ == "__main__":
    main()
