#!/usr/bin/env python3
"""Writes src/airframe/presets/uh60a.toml from GenHel's UH-60A airframe tables in their source
units (ft, ft^2, ft^3, in, kt).

Source: Howlett, J. J. (1981), "UH-60A Black Hawk Engineering Simulation Program: Volume I -
Mathematical Model", NASA CR-166309 (GenHel), as transcribed with page references in the public
GenHel-based repositories jgaston93/eyas (data/uh60a/airframe/*.csv and
data/uh60a/genhel/airframe_constants_5_2_5_3.txt, commit 77f36d24) and MrChillStorm/UH-60
(fdm/data/genhel_empennage.py, fdm/uh60data.py, commit c610176c), which agree. Second-hand: the
tables are read from the NASA scan by those projects, not by us. See docs/references.md
section 4.

Run: python3 scripts/uh60a_airframe.py > src/airframe/presets/uh60a.toml
"""

FT = 0.3048
IN = 0.0254
KT = 1852.0 / 3600.0

# Hub (GenHel Table 4.1): FS 341.2 in, BL 0, WL 315.0 in. Positions are relative to it in the
# airframe frame: x aft = FS - 341.2, y starboard = BL, z up = WL - 315.
HUB = (341.2, 0.0, 315.0)


def pos(fs, bl, wl):
    return [round((fs - HUB[0]) * IN, 4), round(bl * IN, 4), round((wl - HUB[2]) * IN, 4)]


# Fuselage, tail off, wind axes at the mounting point FS 345.5 / WL 234.0 (Tables 2.5.3, 2.5.6,
# 2.5.9, pp. 5.2-17 to 5.2-19): D/q, L/q in ft^2, M/q in ft^3 (nose up) against ALFWF, deg.
FUS = [
    (-90, 150, -24, -200), (-80, 145, -54, -470), (-70, 133, -72, -645), (-60, 114, -81, -730),
    (-50, 88, -85, -760), (-40, 61, -83, -760), (-30, 45.08, -70, -740), (-25, 37.38, -52, -700),
    (-20, 31.68, -35, -630), (-15, 27.48, -25, -520), (-10, 25.06, -13, -380), (-5, 23.58, -5, -230),
    (0, 23.58, 1, -90), (5, 25.08, 10, 10), (10, 27.58, 20, 100), (15, 31.28, 25, 290),
    (20, 36.58, 30, 450), (25, 43.08, 34, 600), (30, 51.08, 37, 750), (40, 66, 43, 810),
    (50, 84, 48, 825), (60, 110, 50, 780), (70, 132, 48, 650), (80, 145, 39, 470), (90, 150, 22, 200),
]
# Main-rotor wash factors on the fuselage (Tables 2.5.1, 2.5.2): rows a1 = -6, 0, 6 deg.
CHI = [0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100]
A1 = [-6, 0, 6]
FUS_KX = [[0.08, 0.18, 0.3, 0.43, 0.55, 0.66, 0.79, 0.9, 1.03, 0.55, 0.0],
          [0.0, 0.1, 0.21, 0.32, 0.42, 0.54, 0.66, 0.8, 0.94, 0.5, 0.0],
          [-0.12, 0.02, 0.08, 0.18, 0.28, 0.4, 0.53, 0.67, 0.82, 0.4, 0.0]]
FUS_KZ = [[1.11, 1.09, 1.08, 1.065, 1.05, 1.04, 1.02, 1.01, 1.0, 0.88, 0.6],
          [1.12, 1.12, 1.12, 1.12, 1.12, 1.12, 1.12, 1.12, 1.11, 0.96, 0.6],
          [1.15, 1.15, 1.15, 1.15, 1.16, 1.17, 1.18, 1.22, 1.16, 0.98, 0.6]]
# Stabilator (section 5.3): FS 700.1, WL 244.0, S = 45 ft^2, NACA 0014; cl, cd against its angle
# of attack (Tables 3.5.5, 3.5.6).
STAB_ALPHA = [-90, -80, -70, -60, -50, -40, -30, -25, -20, -15, -10, -5, 0,
              5, 10, 15, 20, 25, 30, 40, 50, 60, 70, 80, 90]
STAB_CL = [0, -0.294, -0.558, -0.745, -0.847, -0.847, -0.745, -0.795, -0.95, -1.03, -0.71, -0.356, 0,
           0.356, 0.71, 1.03, 0.95, 0.795, 0.745, 0.847, 0.847, 0.745, 0.558, 0.294, 0]
STAB_CD = [1.2, 1.161, 1.05, 0.888, 0.782, 0.531, 0.43, 0.37, 0.36, 0.19, 0.04, 0.022, 0.01,
           0.022, 0.04, 0.19, 0.36, 0.37, 0.43, 0.531, 0.782, 0.888, 1.05, 1.161, 1.2]
# Dynamic-pressure ratio and fuselage downwash (deg) at the stabilator against ALFWF (Tables
# 3.5.3, 3.5.4; the ratio held at 1 beyond +-30 deg).
QH_ALPHA = [-30, -25, -20, -15, -10, -5, 0, 5, 10, 15, 20, 25, 30]
QH = [1.0, 1.0, 0.95, 0.76, 0.76, 0.76, 0.73, 0.76, 0.76, 0.82, 0.91, 1.0, 1.0]
EPS = [1.8, 1.4, 1.1, 0.8, 0.55, 0.5, 0.45, 0.4, 0.38, 0.33, 0.19, -0.12, -0.4]
# Main-rotor wash factors at the horizontal tail (Tables 3.5.1, 3.5.2).
TAIL_KX = [[0.0, -0.2, 0.05, 0.3, 0.54, 0.8, 1.04, 1.3, 1.55, 0.8, 0.0],
           [-0.4, -0.6, -0.2, 0.12, 0.36, 0.6, 0.83, 1.06, 1.3, 0.66, 0.0],
           [-0.56, -0.8, -0.74, -0.32, 0.04, 0.32, 0.6, 0.86, 1.12, 0.54, 0.0]]
TAIL_KZ = [[-0.13, 0.8, 1.8, 1.82, 1.86, 1.88, 1.91, 1.94, 1.69, 1.42, 1.14],
           [0.4, 0.94, 1.84, 1.91, 1.98, 2.04, 2.08, 2.14, 1.89, 1.62, 1.35],
           [0.78, 1.36, 1.91, 1.98, 2.06, 2.14, 2.21, 2.28, 2.16, 1.96, 1.56]]
# Stabilator schedule (GenHel Fig. 5.1.7, p. 5.5-18, settled, no feedback) at 50 % collective:
# 42 deg to 30 kt, 5.214 at 80 kt, -2.2833 at 147 kt; limited to the travel -8..39 deg
# (Hilbert, NASA TM-85890).
SCHED_KT = [0, 30, 80, 147]
SCHED_DEG = [39.0, 39.0, 5.214, -2.2833]


def num(x, nd):
    s = f"{round(x, nd):g}"
    return s if any(ch in s for ch in ".e") else s + ".0"


def arr(v, nd=5):
    return "[" + ", ".join(num(x, nd) for x in v) + "]"


def table(rows, nd=4):
    return "[\n" + "".join(f"  {arr(r, nd)},\n" for r in rows) + "]"


def main():
    a2 = FT * FT
    a3 = FT ** 3
    print(f"""# UH-60A airframe aerodynamics (rotorfault), GenHel's tables (Howlett 1981, NASA CR-166309), in
# SI: written by scripts/uh60a_airframe.py from the tables in their source units (ft^2, ft^3, in,
# kt), which names where each table was read and the public transcriptions it was taken from.
# Second-hand data: read from the NASA scan by those projects. Positions relative to the main-rotor
# hub (FS 341.2 in, WL 315.0 in), airframe frame: x aft along the fuselage reference line, y
# starboard, z up, m.
units = "SI"
name = "uh60a"
description = "UH-60A fuselage, stabilator and tail rotor (GenHel)"
shaft_tilt_deg = 3.0             # GenHel: shaft 3 deg forward on the airframe

[fuselage]                       # tail off, wind axes, mounting point FS 345.5 / WL 234.0 (Tables 2.5.3, 2.5.6, 2.5.9)
reference_m = {pos(345.5, 0.0, 234.0)}
alpha_deg = {arr([r[0] for r in FUS])}
drag_m2 = {arr([r[1] * a2 for r in FUS], 4)}
lift_m2 = {arr([r[2] * a2 for r in FUS], 4)}
pitch_m3 = {arr([r[3] * a3 for r in FUS], 4)}

[fuselage.wash]                  # main-rotor wash factors on the fuselage (Tables 2.5.1, 2.5.2)
skew_deg = {arr(CHI)}
flapping_deg = {arr(A1)}
kx = {table(FUS_KX)}
kz = {table(FUS_KZ)}

[stabilator]                     # FS 700.1 / WL 244.0, 45 ft^2, NACA 0014 (Tables 3.5.3-3.5.6)
position_m = {pos(700.1, 0.0, 244.0)}
area_m2 = {round(45.0 * a2, 4)}
alpha_deg = {arr(STAB_ALPHA)}
cl = {arr(STAB_CL)}
cd = {arr(STAB_CD)}
# GenHel's schedule (Fig. 5.1.7) at 50 % collective, 0, 30, 80, 147 kt, within the travel -8..39 deg
schedule_airspeed_m_s = {arr([v * KT for v in SCHED_KT], 3)}
schedule_incidence_deg = {arr(SCHED_DEG)}
fuselage_alpha_deg = {arr(QH_ALPHA)}
q_ratio = {arr(QH)}
downwash_deg = {arr(EPS)}

[stabilator.wash]                # main-rotor wash factors at the horizontal tail (Tables 3.5.1, 3.5.2)
skew_deg = {arr(CHI)}
flapping_deg = {arr(A1)}
kx = {table(TAIL_KX)}
kz = {table(TAIL_KZ)}

[tail_rotor]                     # GenHel Table 4.1: FS 732.0, BL 14 (starboard), WL 324.7
position_m = {pos(732.0, 14.0, 324.7)}
radius_m = {round(5.5 * FT, 4)}             # 5.5 ft
solidity = 0.1875
rotor_speed_rad_per_s = 124.62
cant_deg = 20.0                  # thrust canted 20 deg up
cd0 = 0.0105                     # assumed (SC1095 at the tail rotor's Reynolds number, as public simulations assume)
induced_power_factor = 1.15      # assumed, the main rotor's typical value""")


if __name__ == "__main__":
    main()
