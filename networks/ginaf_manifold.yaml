# One corner's damper manifold (the remote valve block) with its tubing: thesis section 2.4,
# figures 2.7-2.9 (hydraulic scheme), 3.16 and 3.19 (model of one flow).
#
# Compression (open arrows in figure 2.7): oil leaves the piston chamber through two type-3
# normally-closed valves in parallel with the type-4 relief valve, passes the block's check
# valve into the gallery, and from there fills the rod chamber (the ring volume) and pushes
# the excess (the stamp volume) into the accumulator.
# Extension (closed arrows): oil leaves the rod chamber through the type-2 valve in parallel
# with the type-5 relief valve into the piston chamber; the type-1 check valve lets the missing
# stamp volume come from the accumulator.
#
# The type-2 valve opens as under fast flow variation (thesis table 4.2, section 4.2).
# The check valves that route the two flows through their own valve sets are modelled as
# type-1 check valves (the only check valve type in the block, thesis 4.1). Every part uses the
# component spec identified from the bench (`hydronet bench fit`, components/*.yaml).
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
  cv1: ../components/cv1.yaml
  hose: ../components/hose_B.yaml
  elbow: ../components/elbow_B.yaml
  fitting: ../components/fitting_B.yaml
nodes:
  piston_elbow: junction     # cylinder piston port, before its hose
  piston_line: junction      # manifold piston-side gallery
  rod_elbow: junction
  rod_line: junction         # manifold rod-side gallery
  compression_out: junction  # downstream of the compression valve set
  extension_out: junction    # downstream of the extension valve set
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
  compression_check: { component: cv1, from: compression_out, to: gallery }
  extension:                    # rod flow, eq. 2.21 and figure 2.9
    kind: parallel
    from: rod_line
    to: extension_out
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
  extension_check: { component: cv1, from: extension_out, to: piston_line }
  refill_check: { component: cv1, from: gallery, to: piston_line }   # type 1: accumulator -> cylinder
  rod_fill_check: { component: cv1, from: gallery, to: rod_line }
  gallery_fitting: { component: fitting, from: gallery, to: accumulator_line }
  accumulator_hose: { component: hose, from: accumulator_line, to: accumulator }
