#!/usr/bin/env python3
"""Writes the seed inputs of the fuzz targets into a folder per target (default: build-fuzz/seeds/), from the
shipped scenarios and campaigns and from small hand-made files; scripts/fuzz.sh --merge then minimises them with
what fuzzing found into tests/fuzz/corpus/. Run from the repository root."""
import pathlib
import struct
import sys

root = pathlib.Path(".")
out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "build-fuzz/seeds")


def put(target, name, data):
    d = out / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data if isinstance(data, bytes) else data.encode())


DEMOS = ("demo,t,x0,x1\n0,0,0,0\n0,0.1,0.1,0.05\n0,0.2,0.18,0.1\n0,0.3,0.24,0.14\n0,0.4,0.28,0.17\n"
         "1,0,1,0\n1,0.1,0.9,0.02\n1,0.2,0.82,0.05\n1,0.3,0.76,0.07\n1,0.4,0.72,0.08\n")
DEMOS_VEL = "demo,t,x0,v0\na,0,0,1\na,0.5,0.5,1\nb,0,1,-1\nb,0.5,0.5,-1\n"

scenarios = sorted((root / "scenarios").glob("*.yaml"))
for s in scenarios:
    text = s.read_text()
    put("scenario", s.stem, text)
    # START: lockstep (0), time scale 1, deadline fraction 1, pace 0 (tests/fuzz/fuzz_support.hpp: number()).
    put("start", s.stem, bytes([0, 2, 2, 0]) + text.encode())
    put("start", s.stem + "_rt", bytes([1, 4, 2, 0]) + text.encode())
put("scenario", "gmr", "plant: {model: gmr, demonstrations: demos.csv, components: 2, max_iterations: 5}\n"
    "reference: {type: demonstration, path: demos.csv, demo: 1}\nt_final: 0.3\n")
put("scenario", "csv_reference", "reference: {type: csv, path: reference.csv}\n")
put("scenario", "values", "disturbances:\n  - {profile: values, path: values.csv, window: [0.5, 0.52]}\n")
put("scenario", "overrides", "controller: {type: pid, kp: 1}\n\0controller.kp=2\0xi0=[0.1, 0]\0t_final=1")
put("scenario", "safety", "plant:\n  safety: {u_max: [2, 3], u_limit: refuse, safe_command: value, "
    "safe_value: [0.5, 0.5], on_command_loss: degrade, command_timeout_periods: 2}\n")
put("start", "json", bytes([0, 2, 2, 0]) +
    b'{"name": "r", "h": 0.01, "t_final": 0.1, "xi0": [0, 0], "target": [1, 0.6], "controller": {"type": "ipi"}}')

for c in sorted((root / "scenarios" / "campaigns").glob("*.yaml")):
    put("campaign", c.stem, c.read_text().replace("../03_pma_reference_1.yaml", "03_pma_reference_1.yaml"))
put("campaign", "small", "studies:\n  - {scenario: 03_pma_reference_1.yaml, algorithm: [bfo, LN_SBPLX], "
    "seed: [1, 2], set: ['controller.kp=2'], optimizer: {max_evaluations: 10}}\n")

put("demonstrations_csv", "positions", DEMOS)
put("demonstrations_csv", "velocities", DEMOS_VEL)
put("demonstrations_csv", "bom_crlf", "\ufeff" + DEMOS.replace("\n", "\r\n"))
# gmr_model: components 2, seed 1, 10 EM iterations, 5 Lloyd iterations, tolerance 2^-30, regularization 2^-20.
put("gmr_model", "two_demos", bytes([2, 1, 10, 5, 30, 20]) + DEMOS.encode())
put("gmr_model", "one_component", bytes([1, 7, 3, 0, 10, 10]) + DEMOS_VEL.encode())


def element(dtype, payload):
    pad = (-len(payload)) % 8
    return struct.pack("<II", dtype, len(payload)) + payload + b"\0" * pad


MI_INT8, MI_INT32, MI_UINT32, MI_DOUBLE, MI_MATRIX = 1, 5, 6, 9, 14
MX_CELL, MX_STRUCT, MX_DOUBLE = 1, 2, 6


def matrix(cls, dims, name, body):
    flags = element(MI_UINT32, struct.pack("<II", cls, 0))
    return element(MI_MATRIX, flags + element(MI_INT32, struct.pack("<%di" % len(dims), *dims)) +
                   element(MI_INT8, name.encode()) + body)


def double(rows, cols, values):
    return matrix(MX_DOUBLE, [rows, cols], "", element(MI_DOUBLE, struct.pack("<%dd" % len(values), *values)))


def lasa_struct(n):
    pos = [v for j in range(n) for v in (j / n, 1 - j / n)]
    vel = [v for j in range(n) for v in (1.0, -1.0)]
    t = [j * 0.1 for j in range(n)]
    names = b"".join(f.encode().ljust(8, b"\0") for f in ("pos", "vel", "t", "dt"))
    body = struct.pack("<HHi", MI_INT32, 4, 8) + element(MI_INT8, names)
    body += double(2, n, pos) + double(2, n, vel) + double(1, n, t) + double(1, 1, [0.1])
    return matrix(MX_STRUCT, [1, 1], "", body)


def mat_file(cells):
    header = b"MATLAB 5.0 MAT-file, written by tests/fuzz/make_seeds.py".ljust(116, b" ")
    header += b"\0" * 8 + struct.pack("<H", 0x0100) + b"IM"
    return header + matrix(MX_CELL, [1, len(cells)], "demos", b"".join(cells))


put("demonstrations_mat", "lasa_two", mat_file([lasa_struct(4), lasa_struct(3)]))
put("demonstrations_mat", "lasa_one", mat_file([lasa_struct(2)]))

put("plant_samples", "claim_then_commands",
    bytes([0, 0, 0, 1, 1, 0, 0, 4, 1, 1] + [1, 100, 2, 40, 40, 0, 1, 0, 0, 4, 3, 3] * 8))
put("plant_samples", "injection", bytes([0, 32, 0, 1, 1, 0, 0, 4, 1, 1, 3, 1, 0, 0, 0, 1, 2, 2, 4, 40, 40, 40, 40]))
put("state_intake", "held_then_plant", bytes([2, 12, 12, 12, 20, 2, 40, 40, 0] + [0, 0] + [20, 2, 40, 40, 1]))
put("gains", "one_set", bytes([1, 1, 2, 130, 8, 140, 20, 120, 2, 128]))
put("gains", "two_sets", bytes([1, 2] + [2, 2, 2, 2] * 2))
for d in ("06_disturbance_linear", "07_disturbance_log"):
    text = (root / "scenarios" / (d + ".yaml")).read_text()
    put("disturbance_entries", d, bytes([1, 0]) + text[text.index("disturbances:"):].encode())
put("disturbance_entries", "profiles", bytes([2, 1]) + b"disturbances:\n"
    b"  - {profile: pulse, amplitude: 1, width_steps: 2, period_steps: 5, window: [0.01, 0.05]}\n"
    b"  - {profile: ramp, slope: 1, offset: 0, window: [0.01, 0.02], axes: [0]}\n"
    b"  - {profile: sinusoid, amplitude: 1, frequency_hz: 2, phase: 0, window: [0, 0.01]}\n"
    b"  - {profile: noise, stddev: 0.1, seed: 3, window: [0, 0.01], window_mode: inclusive}\n"
    b"  - {profile: values, path: values.csv, window: [0.0, 0.04]}\n")
print("seeds in", out)
