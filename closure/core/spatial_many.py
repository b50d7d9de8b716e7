"""3-D grasps with four or more contacts (placeholder: not yet decided)."""

from closure.errors import InvalidGrasp


def decide(grasp):
    raise InvalidGrasp(f"a 3-D grasp with {grasp.k} contacts: 3-D grasps with four or more contacts are "
                       "not yet decided")
