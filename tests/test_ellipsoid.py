"""The secondary manipulability ellipsoid (Section 3, Fig. 1)."""

from __future__ import annotations

import numpy as np
import pytest

import redik
from tests.conftest import PAPER_FORCE, PAPER_Q0, PAPER_TARGET


@pytest.fixture
def paper(planar: redik.Robot):
    return (
        redik.PositionTask(planar, "ee", PAPER_TARGET, axes="xy"),
        redik.StaticTorqueTask(planar, "ee", PAPER_FORCE),
    )


def test_axes_are_the_eigenvectors_of_j_s_n_pa(paper) -> None:
    primary, secondary = paper
    ellipsoid = redik.secondary_ellipsoid(primary, secondary, PAPER_Q0)
    assert ellipsoid.redundancy == 2
    assert ellipsoid.axes.shape == (4, 2) and ellipsoid.lengths.shape == (2,)
    np.testing.assert_allclose(ellipsoid.axes.T @ ellipsoid.axes, np.eye(2), atol=1e-12)
    jacobian_p = primary.jacobian(PAPER_Q0)
    jacobian_s = secondary.jacobian(PAPER_Q0)
    projector = np.eye(4) - np.linalg.pinv(jacobian_p) @ jacobian_p
    product = jacobian_s @ projector
    # principal axes: eigenvectors of J_S N_PA (J_S N_PA)^T with the singular values as lengths
    values, vectors = np.linalg.eigh(product @ product.T)
    np.testing.assert_allclose(np.sqrt(values[-2:][::-1]), ellipsoid.lengths, rtol=1e-10)
    np.testing.assert_allclose(np.abs(vectors[:, -2:][:, ::-1].T @ ellipsoid.axes), np.eye(2), atol=1e-8)
    # the full ellipsoid of J_S contains the secondary one
    assert ellipsoid.full_lengths.shape == (4,)
    assert ellipsoid.full_lengths[0] >= ellipsoid.lengths[0]


def test_span_does_not_depend_on_the_weighting(paper, panda: redik.Robot) -> None:
    """Eq. (26): U_PA U_PA^T = U_PB U_PB^T; the lengths do depend on A."""
    primary, secondary = paper
    rng = np.random.default_rng(0)
    basis = rng.standard_normal((4, 4))
    weighting = basis @ basis.T + 0.5 * np.eye(4)
    plain = redik.secondary_ellipsoid(primary, secondary, PAPER_Q0)
    for choice in ("inertia", weighting):
        weighted = redik.secondary_ellipsoid(primary, secondary, PAPER_Q0, weighting=choice)
        np.testing.assert_allclose(weighted.projector, plain.projector, atol=1e-10)
        assert not np.allclose(weighted.lengths, plain.lengths)
    q = panda.random_configuration(3)
    hand = redik.PositionTask(panda, "panda_hand_tcp", [0.5, 0.0, 0.4])
    elbow = redik.PositionTask(panda, "panda_link4", [0.0, 0.0, 0.0])
    both = [redik.secondary_ellipsoid(hand, elbow, q, weighting=w) for w in (None, "inertia")]
    # D = 4 >= l = 3, yet the elbow can only move on a sphere about the
    # shoulder: rank(J_S N_PA) = 2 and the ellipsoid is a flat disc.
    assert both[0].redundancy == 4
    assert both[0].axes.shape == (3, 2)
    np.testing.assert_allclose(both[0].projector, both[1].projector, atol=1e-10)


def test_unit_null_space_motions_reach_the_surface(paper) -> None:
    primary, secondary = paper
    ellipsoid = redik.secondary_ellipsoid(primary, secondary, PAPER_Q0)
    jacobian_p = primary.jacobian(PAPER_Q0)
    null = np.linalg.svd(jacobian_p)[2][2:].T
    for angle in np.linspace(0.0, 2 * np.pi, 13):
        motion = null @ np.array([np.cos(angle), np.sin(angle)])
        image = secondary.jacobian(PAPER_Q0) @ motion
        coordinates = ellipsoid.axes.T @ image / ellipsoid.lengths
        np.testing.assert_allclose(np.linalg.norm(coordinates), 1.0, atol=1e-10)
        np.testing.assert_allclose(ellipsoid.projector @ image, image, atol=1e-12)


def test_a_scalar_secondary_has_a_one_axis_ellipsoid(planar: redik.Robot) -> None:
    primary = redik.PositionTask(planar, "ee", PAPER_TARGET, axes="xy")
    elbow_height = redik.PositionTask(planar, "link3", [0.5], axes="y")
    ellipsoid = redik.secondary_ellipsoid(primary, elbow_height, PAPER_Q0)
    assert ellipsoid.redundancy == 2
    assert ellipsoid.axes.shape == (1, 1)
