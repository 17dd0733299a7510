#!/usr/bin/env python3
"""Writes two 25 m x 25 m floors that are not pillar floors, as ROS map_server maps (PGM + YAML,
0.1 m cells, origin 0), for testing a trigger on layouts it never saw (docs/imitation.md):

- warehouse: six shelf rows, 0.8 m deep and 8.5 m long, in two banks with a 3 m cross aisle,
  2.6 m aisles between rows, and an open strip 3 m wide along each wall;
- office: an outer wall, a corridor 3 m wide across the middle and eight rooms off it, each
  with a 1.4 m door; the corners (where the derived scenario puts starts and goals) are open.

usage: make_floors.py [OUT_DIR]   (default: experiments/maps). Standard library only; the
output is a pure function of this file.
"""
import os
import sys

N = 250  # cells per side
RES = 0.1
FREE, OCC = 254, 0


def blank():
    return [[FREE] * N for _ in range(N)]


def box(g, x0, y0, x1, y1):
    """Marks [x0, x1) x [y0, y1) metres occupied (y up: row 0 is the top of the image)."""
    for y in range(int(round(y0 / RES)), int(round(y1 / RES))):
        for x in range(int(round(x0 / RES)), int(round(x1 / RES))):
            if 0 <= x < N and 0 <= y < N:
                g[N - 1 - y][x] = OCC


def warehouse():
    g = blank()
    for bank_y0 in (3.0, 13.5):  # two banks of shelves, a cross aisle between them
        for k in range(6):
            x = 3.3 + k * 3.4
            box(g, x, bank_y0, x + 0.8, bank_y0 + 8.5)
    return g


def office():
    g = blank()
    wall = 0.2
    # corridor: y in [11, 14]; rooms above and below, four on each side
    for x0 in (0.0, 6.25, 12.5, 18.75):
        # room walls perpendicular to the corridor
        box(g, x0, 3.0, x0 + wall, 11.0)
        box(g, x0, 14.0, x0 + wall, 22.0)
        # corridor walls with a door per room
        door = x0 + 2.5
        box(g, x0, 11.0 - wall, door, 11.0)
        box(g, door + 1.4, 11.0 - wall, x0 + 6.25, 11.0)
        box(g, x0, 14.0, door, 14.0 + wall)
        box(g, door + 1.4, 14.0, x0 + 6.25, 14.0 + wall)
        # the rooms' outer walls, leaving the floor's border strips open
        box(g, x0, 3.0, x0 + 6.25, 3.0 + wall)
        box(g, x0, 22.0 - wall, x0 + 6.25, 22.0)
    # the first room walls start at x = 0: move them off the border strip
    for row in g:
        for x in range(0, 25):
            row[x] = FREE
    box(g, 2.5, 3.0, 2.5 + wall, 11.0)
    box(g, 2.5, 14.0, 2.5 + wall, 22.0)
    return g


def write(out, name, g):
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, f"{name}.pgm"), "wb") as f:
        f.write(f"P5\n{N} {N}\n255\n".encode())
        f.write(bytes(v for row in g for v in row))
    with open(os.path.join(out, f"{name}.yaml"), "w") as f:
        f.write(f"image: {name}.pgm\nmode: trinary\nresolution: {RES}\norigin: [0.0, 0.0, 0.0]\n"
                "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "experiments/maps"
    write(out, "warehouse", warehouse())
    write(out, "office", office())
    print(f"wrote {out}/warehouse.{{pgm,yaml}} and {out}/office.{{pgm,yaml}}")


if __name__ == "__main__":
    main()
