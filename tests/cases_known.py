"""Hand-made grasps with known verdicts and the reason for each.

Coordinates are dyadic so every case is exact in floats; mu is 0, 1/2, 1
or another exact value unless a case says otherwise. Each entry:
(name, points, normals, mu, expected verdict, paper's literal verdict or
None when it agrees, reason).
"""

from closure import Verdict

FC, EQ, NO = Verdict.FORCE_CLOSURE, Verdict.EQUILIBRIUM, Verdict.NO_EQUILIBRIUM
S3 = 0.8660254037844386  # float(sqrt(3)/2)
MU10 = 0.17632698070846498  # tan(radians(10)) as a float

CASES = [
    # ---- 2-D -------------------------------------------------------------
    ("disc-120-mu-quarter", [[1, 0], [-0.5, S3], [-0.5, -S3]], [[-1, 0], [0.5, -S3], [0.5, S3]], 0.25, FC, None,
     "three fingers at 120 degrees pushing to the centre: the normals meet at the centre, strictly inside every cone"),
    ("disc-120-frictionless", [[1, 0], [-0.5, S3], [-0.5, -S3]], [[-1, 0], [0.5, -S3], [0.5, S3]], 0.0, EQ, None,
     "mu = 0: the normal lines are concurrent, so an equilibrium exists, but rays have no interior: never FC in 2-D"),
    ("squeeze-plus-pusher", [[0, 0], [4, 0], [2, 2]], [[1, 0], [-1, 0], [0, -1]], 0.5, FC, None,
     "two opposite fingers tilt their forces up inside the cones; the lines meet on x = 2, the pusher's line"),
    ("squeeze-plus-pusher-frictionless", [[0, 0], [4, 0], [2, 2]], [[1, 0], [-1, 0], [0, -1]], 0.0, EQ, None,
     "only the two-finger squeeze along y = 0 balances; the pusher's force has nothing to oppose it"),
    ("all-push-up", [[0, 0], [4, 0], [2, 2]], [[0, 1], [0, 1], [0, 1]], 0.5, NO, None,
     "every admissible force has a positive y component, so no nonzero forces sum to zero"),
    ("collinear-all-up", [[0, 0], [1, 0], [2, 0]], [[0, 1], [0, 1], [0, 1]], 0.5, NO, None,
     "collinear contacts, all forces point up: the y components cannot cancel"),
    ("collinear-three-point-bending", [[0, 0], [1, 0], [2, 0]], [[0, 1], [0, -1], [0, 1]], 0.5, FC, None,
     "collinear contacts in 2-D keep full rank; forces (0,1), (0,-2), (0,1) along the normals are internal and strictly inside"),
    ("collinear-bending-frictionless", [[0, 0], [1, 0], [2, 0]], [[0, 1], [0, -1], [0, 1]], 0.0, EQ, NO,
     "the same parallel force system on rays: marginal equilibrium; the paper's points B_jk do not exist (all boundary lines parallel)"),
    ("coincident-three", [[0, 0], [0, 0], [0, 0]], [[1, 0], [-0.5, S3], [-0.5, -S3]], 0.5, EQ, None,
     "one contact point: the grasp map has rank 2 (no torque about it), so equilibrium without force closure"),
    ("two-coincident-plus-one", [[0, 0], [0, 0], [0, 1]], [[1, 0], [-1, 0], [0, -1]], 0.5, FC, EQ,
     "forces (1, 2/5), (-1, 2/5) at the origin and (0, -4/5) at (0, 1) are internal and strictly inside; the paper's points degenerate at the shared contact"),
    ("parallel-normals-frictionless", [[0, 0], [1, 1], [2, 0]], [[0, 1], [0, -1], [0, 1]], 0.0, EQ, NO,
     "forces (0,1), (0,-2), (0,1) meet at infinity: a parallel force system, marginal; no B_jk exists"),
    ("parallel-normals-friction", [[0, 0], [1, 1], [2, 0]], [[0, 1], [0, -1], [0, 1]], 0.5, FC, None,
     "the same parallel system lies along the cone axes, strictly inside: force closure"),
    ("pusher-pushes-away", [[0, 0], [4, 0], [2, 3]], [[1, 0], [-1, 0], [0, 1]], 0.5, FC, None,
     "fingers 1, 2 pull down by friction ((1,-2/5), (-1,-2/5)) and meet at (2,-4/5) on the third finger's line"),
    ("three-lines-through-one-point", [[0, 0], [2, 0], [1, 2]], [[0, 1], [0, 1], [0, -1]], [1.0, 1.0, 0.0], FC, EQ,
     "edges y = x and y = 2 - x meet at (1, 1) on the frictionless line x = 1, and the upper cones overlap all along x = 1 "
     "above it: forces meeting at (1, 5) with f3 on its open ray; a frictionless third finger does not spoil force closure "
     "(the paper asks for a B_jk strictly inside a cone, impossible for a ray)"),
    ("three-lines-third-with-friction", [[0, 0], [2, 0], [1, 2]], [[0, 1], [0, 1], [0, -1]], [1.0, 1.0, 0.5], FC, None,
     "with friction at the third finger the three double cones share interior points near (1, 3/2)"),
    ("B-on-a-contact", [[0, 0], [2, 0], [0, 5]], [[1, 1], [-1, 0], [0, 1]], [1.0, 0.0, 0.0], EQ, None,
     "cone 1 has edge y = 0 through contact 2; lines of contacts 2 and 3 meet at contact 1 (B_23 = C_1); only the squeeze along y = 0 is admissible"),
    ("edge-on-both-cone-boundaries", [[0, 0], [4, 0], [2, 2]], [[2, 1], [-2, 1], [0, 1]], 0.5, EQ, None,
     "the edges of cones 1 and 2 are +x and -x: the squeeze along C1C2 is marginal, and every admissible force has y >= 0 "
     "(f3's strictly), so the squeeze is the only equilibrium"),
    ("frictionless-third-finger-fc", [[0, 0], [4, 0], [2, 1]], [[1, 0], [-1, 0], [1, 0]], [0.5, 0.5, 0.0], FC, None,
     "f = (3/4,-1/8), (-5/4,1/8), (1/2,0) is internal, strictly inside cones 1, 2 and on the open ray of the frictionless "
     "finger; the edge wrenches span R^3"),
    ("antiparallel-offset", [[0, 0], [4, 1], [2, 8]], [[1, 0], [-1, 0], [0, -1]], 0.0, NO, None,
     "frictionless, antiparallel normals on different lines: the squeeze is not along the normals, nothing balances"),
    # ---- 3-D -------------------------------------------------------------
    ("cube-two-opposite-one-side", [[-1.5, 0, 0], [1.5, 0, 0], [0, 1.5, 0]], [[1, 0, 0], [-1, 0, 0], [0, -1, 0]], MU10, FC, None,
     "the paper's cube, 10 degrees: the planar problem in z = 0 is the squeeze-plus-pusher grasp"),
    ("cube-frictionless", [[-1.5, 0, 0], [1.5, 0, 0], [0, 1.5, 0]], [[1, 0, 0], [-1, 0, 0], [0, -1, 0]], 0.0, EQ, None,
     "mu = 0: only the squeeze along x balances; three frictionless fingers are never FC"),
    ("cube-one-face", [[0, 0, 1.5], [1, 0, 1.5], [0, 1, 1.5]], [[0, 0, -1], [0, 0, -1], [0, 0, -1]], 0.5, NO, None,
     "all three on the top face: every admissible force pushes down"),
    ("collinear-3d-squeeze", [[-1, 0, 0], [1, 0, 0], [0, 0, 0]], [[1, 0, 0], [-1, 0, 0], [0, 1, 0]], 0.5, EQ, NO,
     "collinear contacts are never FC (no moment about their line); the squeeze along the line is an equilibrium"),
    ("collinear-3d-all-up", [[-1, 0, 0], [1, 0, 0], [0, 0, 0]], [[0, 0, 1], [0, 0, 1], [0, 0, 1]], 0.5, NO, None,
     "collinear, all forces have positive z: nothing cancels"),
    ("coincident-3d-tripod", [[0, 0, 0], [0, 0, 0], [0, 0, 0]], [[1, 0, 0], [-0.5, S3, 0], [-0.5, -S3, 0]], 0.5, EQ, NO,
     "one point: the three normals sum to zero; the grasp map has rank 3 only"),
    ("tangent-plane", [[0, 0, 0], [4, 0, 0], [2, 2, 0]], [[2, 0, 1], [-1, 0, 0], [0, -1, 0]], 0.5, EQ, None,
     "n_1 makes angle atan(1/2) = alpha with the contact plane: its planar cone is the ray +x; the squeeze 1-2 uses it, marginally"),
    ("plane-misses-cone", [[0, 0, 0], [4, 0, 0], [2, 2, 0]], [[1, 0, 1], [-1, 0, 0], [0, -1, 0]], 0.5, NO, None,
     "n_1 at 45 degrees to the plane, alpha = atan(1/2) < 45: contact 1 carries no in-plane force, and 2, 3 cannot squeeze"),
    ("plane-misses-cone-squeeze", [[2, 2, 0], [4, 0, 0], [0, 0, 0]], [[0, 1, 1], [-1, 0, 0], [1, 0, 0]], 0.5, EQ, NO,
     "contact 1's cone misses the plane; contacts 2 and 3 squeeze along x: a two-finger equilibrium the paper's points miss"),
    ("wedge-edge-through-contact", [[0, 0, 0], [1, 1, 0], [2, -3, 0]], [[1, 0, 2], [-1, -1, 0], [0, 0, 1]], [3.0, 0.0, 0.5], EQ, NO,
     "n_1 = (1,0,2), mu = 3: cos(theta) = cos(alpha)/cos(beta) = 1/sqrt(2), so the planar edge (1,1,0) runs through contact 2, "
     "whose frictionless force pushes back along it: a marginal squeeze"),
    ("collinear-3d-marginal", [[0, 0, 1], [0, 0, 0], [0, 0, 2]], [[0, 0, 1], [0, 1, 0], [0, 1, -2]], [1.0, 0.0, 0.0], EQ, NO,
     "contacts on the z axis; f = (0,-2,2), (0,1,0), (0,1,-2) is internal with f_1 on its cone's boundary (45 degrees) and "
     "the others on their frictionless rays: the only equilibrium, found by the exact test in the plane x = 0"),
    ("collinear-3d-near-marginal", [[3.75, 5.75, 5.75], [-0.25, -0.25, 5.75], [1.75, 2.75, 5.75]],
     [[-1, 0, -4], [2, 4, 0], [2, 4, 0]], 1.5, NO, None,
     "collinear, two equal normals: the best cone margin of an internal force is about -9e-6, too fine for "
     "256-edge pyramids; the separating wrench comes from the exact second-order cone search"),
    ("lifted-disc", [[1, 0, 0], [-0.5, S3, 0], [-0.5, -S3, 0]], [[-1, 0, 0], [0.5, -S3, 0], [0.5, S3, 0]], 0.25, FC, None,
     "the 2-D disc grasp lifted to z = 0: Proposition 5 gives the planar verdict"),
    ("tilted-normals-3d", [[1, 0, 0], [-0.5, S3, 0], [-0.5, -S3, 0]], [[-1, 0, 0.25], [0.5, -S3, 0.25], [0.5, S3, 0.25]], 0.5, FC, None,
     "normals tilted out of the plane by less than alpha: the planar wedges still contain the inward radial forces"),
    ("tilted-too-far-3d", [[1, 0, 0], [-0.5, S3, 0], [-0.5, -S3, 0]], [[-1, 0, 1], [0.5, -S3, 1], [0.5, S3, 1]], 0.5, NO, None,
     "normals tilted by 45 degrees > alpha: no contact carries an in-plane force"),
]
