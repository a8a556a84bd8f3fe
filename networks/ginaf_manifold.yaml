# One corner's damper manifold (the remote valve block) with its tubing: thesis section 2.4,
# figures 2.7-2.9 (hydraulic scheme), 3.16 and 3.19 (model of one flow).
#
# Compression (open arrows in figure 2.7): oil leaves the piston chamber through two type-3
# normally-closed valves in parallel with the type-4 relief valve into the gallery, and from
# there "directly flows to the rod chamber" (the ring volume) while the excess (the stamp
# volume) goes to the accumulator (2.4).
# Extension (closed arrows): oil leaves the rod chamber through the type-2 valve in parallel
# with the type-5 relief valve and "directly flows to the piston chamber"; the type-1 check
# valve lets the missing stamp volume come from the accumulator (2.4, 4.1).
#
# Check valves: the thesis names one check valve in the block (type 1, accumulator -> piston
# chamber, 4.1: crack 0.5 bar, fully open at 3.5 % of the largest bench flow, about 16 L/min):
# `refill_check`. Its model routes the piston flow only through the type-3/type-4 set and the
# rod flow only through the type-2/type-5 set (figures 2.8, 2.9, 3.19), while hydronet's
# nc_valve law is symmetric; two more one-way elements do that routing (ASSUMPTION: light
# poppets as large as the gallery, components/routing_check.yaml, because the thesis's model,
# eq. 3.23, adds no loss for the routing beyond the valve set and the appendages' stagnation
# loss): `compression_check` (the
# compression set discharges into the gallery only) and `rod_fill_check` (the gallery fills
# the rod chamber, the rod flow cannot bypass the extension set). The extension set
# discharges straight into the piston chamber, as the thesis says (no check valve there).
# The type-1 refill valve uses the thesis's 0.5 bar and 16 L/min (components/cv1_thesis.yaml;
# the bench's comparable part, components/cv1.yaml: 0.18 bar, 34 L/min).
# The type-2 valve opens as under fast flow variation (thesis table 4.2, section 4.2).
# Every other part uses the component spec identified from the bench (`hydronet bench fit`,
# components/*.yaml).
#
# Ports: `piston` and `rod` are the cylinder chambers this manifold serves, `accumulator` the
# oil side of its accumulator. A front corner connects its own rod chamber; the rear
# cross-link connects the other side's (networks/ginaf_rear_axle.yaml): data, not code.
circuit: ginaf_manifold
description: GINAF Dakar damper manifold with hoses, connectors and elbows (one corner)
ports: [piston, rod, accumulator]
import:
  nc2: ../components/nc2.yaml
  nc3: ../components/nc3.yaml
  prv4: ../components/prv4.yaml
  prv5: ../components/prv5.yaml
  cv1: ../components/cv1_thesis.yaml   # the thesis's 0.5 bar / 16 L/min (4.1)
  routing: ../components/routing_check.yaml   # ASSUMPTION: light one-way routing elements
  hose: ../components/hose_B.yaml
  elbow: ../components/elbow_B.yaml
  fitting: ../components/fitting_B.yaml
nodes:
  piston_elbow: junction     # cylinder piston port, before its hose
  piston_line: junction      # manifold piston-side gallery
  rod_elbow: junction
  rod_line: junction         # manifold rod-side gallery
  compression_out: junction  # downstream of the compression valve set
  gallery: junction          # accumulator-side gallery of the block
  accumulator_line: junction
branches:
  piston_port: { component: elbow, from: piston, to: piston_elbow }
  piston_hose: { component: hose, from: piston_elbow, to: piston_line }
  rod_port: { component: elbow, from: rod, to: rod_elbow }
  rod_hose: { component: hose, from: rod_elbow, to: rod_line }
  compression:                  # piston flow, eq. 2.22 and figure 2.8
    kind: parallel
    from: piston_line
    to: compression_out
    members:
      nc3_a: { component: nc3 }
      nc3_b: { component: nc3 }
      prv4: { component: prv4 }
  compression_check: { component: routing, from: compression_out, to: gallery }
  extension:                    # rod flow, eq. 2.21 and figure 2.9
    kind: parallel
    from: rod_line
    to: piston_line
    members:
      nc2:
        component: nc2
        # thesis table 4.2: the type-2 opening under fast flow variation, which section 4.2
        # calls the most accurate and chapter 5 uses (figure 5.7); the bench (steady tests
        # only) gives the slow rates (0.947 at 400 mA). Beyond 400-600 mA: clamped (ASSUMPTION,
        # the thesis gives two currents). nc3 keeps its bench table: table 4.2 reports only
        # the type-2 valve's two tests as disputing each other (docs/ginaf.md).
        opening_vs_current_fast:
          - [400 mA, 0.059]
          - [600 mA, 0.12]
      prv5: { component: prv5 }
  refill_check: { component: cv1, from: gallery, to: piston_line }   # type 1: accumulator -> cylinder
  rod_fill_check: { component: routing, from: gallery, to: rod_line }
  gallery_fitting: { component: fitting, from: gallery, to: accumulator_line }
  accumulator_hose: { component: hose, from: accumulator_line, to: accumulator }
