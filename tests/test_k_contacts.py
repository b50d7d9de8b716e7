"""Grasps of k contacts (2 <= k <= 16): input, dispatch, known answers (docs/design.md, "The model")."""

from __future__ import annotations

import numpy as np
import pytest

import closure


@pytest.mark.parametrize("k", [2, 4, 16])
def test_k_contacts_are_valid_input(k):
    pts = [[float(i), 0.0] for i in range(k)]
    g = closure.Grasp(pts, [[0.0, 1.0]] * k, 0.5)
    assert g.k == k and g.points.shape == (k, 2) and g.mu.shape == (k,)
    g = closure.Grasp(pts, [[0.0, 1.0]] * k, [0.25] * k)
    assert g.mu.tolist() == [0.25] * k


@pytest.mark.parametrize("k", [1, 17])
def test_contact_counts_out_of_range_are_named(k):
    with pytest.raises(closure.InvalidGrasp, match=rf"points has shape \({k}, 2\).*2 <= k <= 16"):
        closure.check([[0.0, 0.0]] * k, [[1.0, 0.0]] * k, 0.5)


def test_mu_needs_one_entry_per_contact():
    with pytest.raises(closure.InvalidGrasp, match="mu has 3 entries.*4 \\(one per contact\\)"):
        closure.Grasp([[0.0, 0.0]] * 4, [[1.0, 0.0]] * 4, [0.5] * 3)
    with pytest.raises(closure.InvalidGrasp, match=r"mu has shape \(1, 4\)"):
        closure.Grasp([[0.0, 0.0]] * 4, [[1.0, 0.0]] * 4, np.full((1, 4), 0.5))
    with pytest.raises(closure.InvalidGrasp, match=r"normals has shape \(4, 2\) but points has shape \(3, 2\)"):
        closure.Grasp([[0.0, 0.0]] * 3, [[1.0, 0.0]] * 4, 0.5)


def test_paper_method_is_three_contacts_only():
    with pytest.raises(closure.InvalidGrasp, match="paper.*three-contact.*4 contacts"):
        closure.check([[0.0, 0.0]] * 4, [[1.0, 0.0]] * 4, 0.5, method="paper")
