#!/usr/bin/env python3
"""Writes the `random` class of diagrams/sweeps/envelope.yaml: scenarios drawn uniformly
from issue #9's envelope (surface, tilt, pattern, size, period, force, noise, seed, pause
rotation, turning rate, grab, a person who holds still or lets go early), none of them chosen
by hand, so that the method is judged on situations nobody tuned it on.

    python3 scripts/random_envelope.py [--seed 1] [--n 40]

replaces everything after the `# --- random` marker of the sweep file (the hand-written groups
above it are kept). The same seed writes the same scenarios.
"""
import argparse
import json
import math
import pathlib
import random

MARKER = "  # --- random: drawn from the envelope by scripts/random_envelope.py"
SWEEP = pathlib.Path(__file__).resolve().parent.parent / "diagrams" / "sweeps" / "envelope.yaml"

# Reachable surfaces (as the placement class): name, normal, point, largest pattern (m).
PLACES = [
    ("table", None, "[0.55, 0.0, 0.30]", 0.12),
    ("table_low", "[0, 0, -1]", "[0.50, 0.15, 0.15]", 0.10),
    ("window_x", "[1, 0, 0]", "[0.70, 0.0, 0.45]", 0.10),
    ("door_y", "[0, 1, 0]", "[0.45, 0.35, 0.45]", 0.10),
]


def f(x, d=3):
    """`x` with `d` decimals, trailing zeros dropped."""
    return f"{x:.{d}f}".rstrip("0").rstrip(".") if d > 0 else f"{x:.0f}"


def vec(v):
    return "[" + ", ".join(f(x, 5) for x in v) + "]"


def tilted(rng):
    """The table's normal tilted 0-30 deg about a horizontal axis of any azimuth."""
    th, psi = math.radians(rng.uniform(0, 30)), rng.uniform(0, 2 * math.pi)
    return [-math.sin(psi) * math.sin(th), math.cos(psi) * math.sin(th), -math.cos(th)], math.degrees(th)


def pattern(rng, largest):
    p = rng.choice(["circle", "ellipse", "figure8"])
    s = rng.uniform(0.03, largest)
    if p == "circle":
        return p, f(s), s
    # the second axis 40-80 % of the first (ellipse), 80 % (figure-8, as the paper's 10 x 8 cm)
    r = rng.uniform(0.4, 0.8) if p == "ellipse" else 0.8
    return p, f"[{f(s)}, {f(max(s * r, 0.03))}]", s


def noise(rng):
    ft = f(rng.uniform(0.1, 0.5), 2) if rng.random() < 0.5 else "0.0"
    tr = f(rng.uniform(0.2, 1.0), 2) if rng.random() < 0.4 else "0.0"
    return ft, tr, rng.randrange(1, 10_000)


def unit(rng):
    while True:
        v = [rng.uniform(-1, 1) for _ in range(3)]
        n = math.sqrt(sum(x * x for x in v))
        if 0.2 < n <= 1:
            return [x / n for x in v]


def demo(rng, place=None):
    """A surface, a pattern on it, a period, a force, noise: the common draw."""
    name, n, pt, largest = place or rng.choice(PLACES)
    tag = name
    if n is None:
        nv, deg = tilted(rng)
        n, tag = vec(nv), f"table_tilt{round(deg)}"
    P, S, size = pattern(rng, largest)
    T, F = rng.uniform(2.0, 6.0), math.exp(rng.uniform(math.log(2.0), math.log(20.0)))
    ft, tr, seed = noise(rng)
    return dict(tag=tag, n=n, pt=pt, P=P, S=S, T=f(T, 2), F=f(F, 1), ft=ft, tr=tr, seed=seed,
                size=round(size * 100))


def case(d, extra="", **kw):
    d = {**d, **kw}
    d["name"] = f"{d['tag']}_{d['P']}{d['size']}cm_T{d['T']}_{d['F']}N{extra}_s{d['seed']}"
    def q(v):
        return json.dumps(v) if isinstance(v, str) and (v == "" or any(c in v for c in " ,{}[]:'")) else str(v)

    return "      - {" + ", ".join(f"{k}: {q(v)}" for k, v in d.items() if k not in ("tag", "size")) + "}"


NOISE_SET = ['"ft.noise_std={ft}"', '"ft.seed={seed}"', '"operator.tremor_std={tr}"', '"operator.seed={seed}"']


def group(name, criteria, duration, sets, cases, diagram=None, period='"{T}"', period2=None):
    out = ["  - class: random", f'    name: "rnd_{name}_{{name}}"']
    if diagram:
        out.append(f"    diagram: {diagram}")
    out += [f"    period: {period}"]
    if period2:
        out.append(f"    period2: {period2}")
    out += [f"    duration: {duration}", f"    criteria: [{', '.join(criteria)}]", "    cases:"]
    out += cases
    out += ["    set:"] + [f"      - {s}" for s in sets]
    return "\n".join(out)


def main():
    a = argparse.ArgumentParser()
    a.add_argument("--seed", type=int, default=1)
    a.add_argument("--n", type=int, default=40)
    o = a.parse_args()
    rng = random.Random(o.seed)
    k = {"demo": round(o.n * 0.35), "person": round(o.n * 0.1), "pause": round(o.n * 0.2), "grab": round(o.n * 0.2)}
    k["turn"] = o.n - sum(k.values())
    script = '"operator.script=[{do: approach}, {pre}{do: demonstrate, pattern: {P}, size: {S}, period: {T}, force: {F}, until_kappa: {k}, hold_time: {h}, max_duration: 45.0}, {alone}]"'
    surf = ['"surface.normal={n}"', '"surface.point={pt}"']
    groups = []
    cases = [case(demo(rng), pre="", k=0.99, h=1.0) for _ in range(k["demo"])]
    groups.append(group("demo", ["first_demo", "posture"], 75.0, surf + NOISE_SET + [script], cases))
    cases = []
    for i in range(k["person"]):
        if i % 2 == 0:
            s = rng.uniform(1.0, 8.0)
            cases.append(case(demo(rng), f"_hold{f(s, 1)}s", pre=f"{{do: grab, force: 1.0, duration: {f(s, 1)}}}, ", k=0.99, h=1.0))
        else:
            kk = rng.uniform(0.5, 0.9)
            cases.append(case(demo(rng), f"_letgo{f(kk, 2)}", pre="", k=f(kk, 2), h=0.5))
    groups.append(group("person", ["first_demo", "posture"], 80.0, surf + NOISE_SET + [script], cases))
    cases = []
    for _ in range(k["pause"]):
        d = demo(rng, PLACES[0])
        d["n"], d["tag"] = "[0, 0, -1]", "table"
        # the pause at fixed times as the pause class: the demonstration must be over by 55 s
        d["T"] = f(rng.uniform(2.0, 5.0), 2)
        ax, deg = unit(rng), rng.uniform(10, 40) * rng.choice([-1, 1])
        cases.append(case(d, f"_rot{round(deg)}", axis=vec(ax), deg=f(deg, 1)))
    pause = '"operator.script=[{do: approach}, {do: demonstrate, pattern: {P}, size: {S}, period: {T}, force: {F}, {until}}, {pause}]"'
    groups.append(group("pause", ["first_demo", "pause", "posture"], 90.0,
                        surf + NOISE_SET + ['"surface.schedule=[{at: 59.0, axis: {axis}, angle_deg: {deg}}]"', pause], cases))
    cases = []
    for _ in range(k["grab"]):
        d = demo(rng, PLACES[0])
        d["n"], d["tag"] = "[0, 0, -1]", "table"
        d["T"] = f(rng.uniform(2.0, 4.0), 2)
        P2, S2, _ = pattern(rng, 0.12)
        T2, G = rng.uniform(2.0, 6.0), rng.uniform(40, 60)
        cases.append(case(d, f"_grab{round(G)}_{P2}_T{f(T2, 2)}", G=f(G, 1), P2=P2, S2=S2, T2=f(T2, 2)))
    grab = ('"operator.script=[{do: approach}, {do: demonstrate, pattern: {P}, size: {S}, period: {T}, force: {F}, {until}}, '
            '{do: let_go, duration: 6.0}, {do: grab, force: {G}}, {do: demonstrate, pattern: {P2}, size: {S2}, period: {T2}, '
            'force: {F}, {until}}, {alone}]"')
    groups.append(group("grab", ["first_demo", "grab", "posture"], 100.0,
                        surf + NOISE_SET + ['"surface.schedule=[]"', grab], cases, period2='"{T2}"'))
    cases = []
    for _ in range(k["turn"]):
        rate, deg = rng.uniform(0.5, 2.0), rng.uniform(10, 30) * rng.choice([-1, 1])
        psi = rng.uniform(0, 2 * math.pi)
        ft, tr, seed = noise(rng)
        to = 35.0 + abs(deg) / rate
        name = f"rate{f(rate, 2)}_deg{round(deg)}_az{round(math.degrees(psi))}_ft{ft}_s{seed}"
        cases.append(f"      - {{name: {name}, axis: \"{vec([math.cos(psi), math.sin(psi), 0.0])}\", deg: {f(deg, 1)}, "
                     f"to: {f(to, 2)}, end: {f(to + 10.0, 2)}, ft: {ft}, seed: {seed}}}")
    groups.append(group("turn", ["turning", "posture"], '"{end}"',
                        ['"ft.noise_std={ft}"', '"ft.seed={seed}"', '"surface.schedule=[{from: 35.0, to: {to}, axis: {axis}, angle_deg: {deg}}]"'],
                        cases, diagram="../rotating_surface.yaml", period="3.0"))
    text = SWEEP.read_text()
    head = text.split(MARKER)[0].rstrip("\n")
    body = "\n".join(groups)
    SWEEP.write_text(f"{head}\n\n{MARKER} --seed {o.seed} --n {o.n}\n  # (regenerate, do not edit by hand)\n{body}\n")


if __name__ == "__main__":
    main()
