"""The deformation space: keyframes, C1, equivariance, limbs that keep their length."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from conftest import ROOT, bend, bundled_paths, pose_paths, small_tube
from scipy.spatial.transform import Rotation

from morph import SO3, Euclidean, MeshMorph, VertexBlend, interpolate, load_keyframes
from morph.errors import KeyframeError
from morph.manifolds import SPD, Power
from morph.morphs import DeformationMorph, KendallMorph, SpanMorph
from morph.morphs.deformation import FaceBasis, face_polar

sys.path.insert(0, str(ROOT / "meshes"))
import generate  # noqa: E402


def face_frames(vertices, faces):
    """B(X) of every face, written out (the oracle of the deformation gradients): columns
    v2 - v1, v3 - v1, n / sqrt(|n|) (Sumner & Popović), shape (..., F, 3, 3)."""
    v1, v2, v3 = (vertices[..., faces[:, i], :] for i in range(3))
    e1, e2 = v2 - v1, v3 - v1
    n = np.cross(e1, e2)
    n = n / np.sqrt(np.linalg.norm(n, axis=-1, keepdims=True))
    return np.stack([e1, e2, n], axis=-1)


def polar(d):
    """The polar factors of D (det D > 0) from LAPACK's SVD: R = U V^T, S = R^T D."""
    u, _, vt = np.linalg.svd(d)
    r = u @ vt
    s = np.swapaxes(r, -1, -2) @ d
    return r, (s + np.swapaxes(s, -1, -2)) / 2

METHODS = ["optimal", "alpha", "geodesic"]


def edges(faces):
    e = np.r_[faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]
    return np.unique(np.sort(e, axis=1), axis=0)


def lengths(x, e):
    return np.linalg.norm(x[..., e[:, 0], :] - x[..., e[:, 1], :], axis=-1)


_LOADED: dict = {}


@pytest.fixture(params=["generated", "tube", "starfish", "limb", "cube", "cheburashka", "wolf",
                        "cow"])
def keyframe_set(request, generated):
    if request.param not in _LOADED:
        if request.param == "generated":
            _LOADED[request.param] = generated
        elif request.param in ("tube", "starfish", "limb"):
            _LOADED[request.param] = load_keyframes(bundled_paths(request.param))
        else:
            _LOADED[request.param] = load_keyframes(pose_paths(request.param))
    return _LOADED[request.param]


def rel(a, b):
    return np.abs(a - b).max() / np.abs(b - b.mean(axis=0)).max()


@pytest.mark.slow
def test_keyframes_are_reproduced_in_world_coordinates(keyframe_set):
    """Every set, open and closed (a closed loop asks more turning of some sets), with the
    default method (the other methods' curves interpolate by the same code path:
    test_every_method_reproduces_the_keyframes)."""
    keys, faces = keyframe_set
    # Closed loops on the smaller sets; the large shared pose sets (slow to build in this
    # space) open only.
    for closed in (False, True) if len(keys[0]) < 5000 else (False,):
        _check_keyframes_reproduced(keys, faces, "optimal", closed)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("closed", [False, True], ids=["open", "closed"])
def test_every_method_reproduces_the_keyframes(generated, method, closed):
    _check_keyframes_reproduced(*generated, method, closed)


def _check_keyframes_reproduced(keys, faces, method: str, closed: bool) -> None:
    times = np.cumsum(np.r_[0.0, np.linspace(0.6, 1.7, len(keys) - 1 + closed)])
    try:
        m = MeshMorph(keys, faces, times=times, method=method, closed=closed,
                      space="deformation")
    except KeyframeError as exc:  # a closed loop may ask a half-turn of some pose sets
        assert closed and "half-turn" in str(exc)
        return
    frames = m.frames(times[: len(keys)])
    for j, key in enumerate(keys):
        assert rel(frames[j], key) <= 1e-9


@pytest.mark.parametrize("method", ["optimal", "alpha"])
def test_vertex_trajectories_are_c1(method):
    keys, faces = load_keyframes(bundled_paths("limb"))
    m = MeshMorph(keys, faces, method=method, space="deformation", times=[0, 1, 2.5, 3, 4])
    eps = 1e-4
    for t in m.times[1:-1]:
        x = m.frames([t - 2 * eps, t - eps, t, t + eps, t + 2 * eps])
        right = (-3 * x[2] + 4 * x[3] - x[4]) / (2 * eps)
        left = (3 * x[2] - 4 * x[1] + x[0]) / (2 * eps)
        assert np.linalg.norm(right - left) / np.linalg.norm(right) <= 1e-5


def test_linear_pieces_are_not_c1_but_geodesic_is_continuous():
    keys, faces = load_keyframes(bundled_paths("limb"))
    m = MeshMorph(keys, faces, method="geodesic", space="deformation")
    x = m.frames([1 - 1e-7, 1 + 1e-7])
    assert rel(x[0], x[1]) < 1e-5


def test_similarity_equivariance(generated):
    keys, faces = generated
    r = Rotation.from_rotvec([0.3, -1.1, 0.7]).as_matrix()
    s, b = 2.5, np.array([1.0, -3.0, 0.5])
    m1 = MeshMorph(keys, faces, space="deformation")
    m2 = MeshMorph([s * k @ r + b for k in keys], faces, space="deformation")
    ts = np.linspace(0, 3, 13)
    np.testing.assert_allclose(m2.frames(ts), s * m1.frames(ts) @ r + b, atol=1e-9 * s)


def test_bent_tube_keeps_its_edge_lengths():
    """A tube bent by 144 degrees between two keyframes: every in-between's edges stay within 1%
    of the keyframes' blend; Kendall and the linear blend lose several percent."""
    v, f = small_tube(16, 40)
    k0, k1 = bend(v, 0.0), bend(v, np.radians(144))
    e = edges(f)
    ts = np.linspace(0, 1, 11)
    blend = (1 - ts)[:, None] * lengths(k0, e) + ts[:, None] * lengths(k1, e)
    errors = {}
    for name, m in [("deformation", MeshMorph([k0, k1], f, space="deformation")),
                    ("kendall", MeshMorph([k0, k1], f, space="kendall")),
                    ("linear", VertexBlend([k0, k1], f))]:
        errors[name] = np.abs(lengths(m.frames(ts), e) / blend - 1).max()
    assert errors["deformation"] < 0.01, errors
    assert errors["kendall"] > 0.05 and errors["linear"] > 0.05, errors


def test_rigid_motion_is_interpolated_rigidly():
    v, f = small_tube()
    k0 = bend(v, 0.8, 0.4)
    rot = Rotation.from_rotvec([0.4, 1.9, -0.5])
    k1 = rot.apply(k0) + [2.0, -1.0, 0.5]
    m = MeshMorph([k0, k1], f, space="deformation")
    e = edges(f)
    for t in np.linspace(0, 1, 7):
        x = m.frame(t)
        np.testing.assert_allclose(lengths(x, e), lengths(k0, e), rtol=1e-9)
        # it is k0 moved by the rigid motion's own interpolation
        part = Rotation.from_rotvec(t * rot.as_rotvec())
        c0 = m.centroids[0]
        expected = part.apply(k0 - c0) + (1 - t) * c0 + t * m.centroids[1]
        np.testing.assert_allclose(x, expected, atol=1e-9)


def test_zero_area_faces_do_not_break_the_solve():
    v, f = small_tube()
    f = f.copy()
    f[5] = [f[5, 0], f[5, 0], f[5, 1]]  # a repeated index, as decimation leaves
    keys = [bend(v, 0.0), bend(v, 1.0), bend(v, 1.6, 0.3)]
    m = MeshMorph(keys, f, space="deformation")
    assert not m.deformation.valid[5]
    for j, key in enumerate(keys):
        assert rel(m.frame(j), key) <= 1e-9
    assert np.all(np.isfinite(m.frames(np.linspace(0, 2, 9))))


def test_half_turns_are_a_clear_error():
    v, f = small_tube(12, 30)
    # the top fifth of the tube twisted by 180 degrees about its axis (the rest holds the
    # global alignment, so those faces really turn by a half-turn)
    twisted = v.copy()
    top = v[:, 2] > 1.6
    twisted[top] = Rotation.from_rotvec([0, 0, np.pi]).apply(v[top])
    with pytest.raises(KeyframeError, match="half-turn"):
        MeshMorph([v, twisted], f, space="deformation")


def test_a_vertex_with_only_degenerate_faces_follows_its_own_curve():
    v, f = small_tube()
    n = len(v)
    extra = np.array([[5.0, 0, 0], [5.0, 0, 0], [5.0, 1.0, 0]])  # a collapsed triangle
    faces = np.vstack([f, [[n, n + 1, n + 2]]])
    keys = [np.vstack([bend(v, a), extra + [a, 0, 0]]) for a in (0.0, 0.8, 1.5)]
    m = MeshMorph(keys, faces, space="deformation")
    for j, key in enumerate(keys):
        assert rel(m.frame(j), key) <= 1e-9
    assert np.all(np.isfinite(m.frames(np.linspace(0, 2, 7))))


def test_separate_components_follow_their_own_means():
    v, f = small_tube()
    n = len(v)
    both = np.vstack([v, v + [2.0, 0, 0]])
    faces = np.vstack([f, f + n])
    k0 = both
    k1 = np.vstack([bend(v, 1.0), bend(v, -0.5) + [3.0, 1.0, 0]])
    m = MeshMorph([k0, k1], faces, space="deformation")
    assert rel(m.frame(0.0), k0) <= 1e-9 and rel(m.frame(1.0), k1) <= 1e-9
    mid = m.frame(0.5)
    assert np.linalg.norm(mid[n:].mean(0) - mid[:n].mean(0)) > 1.5  # not collapsed together


def test_frames_at_once_equal_frames_one_by_one():
    keys, faces = load_keyframes(bundled_paths("limb"))
    m = MeshMorph(keys, faces, space="deformation")
    ts = np.linspace(0, 4, 9)
    batch = m.frames(ts)
    np.testing.assert_allclose(batch, np.stack([m.frame(t) for t in ts]), atol=1e-12)
    np.testing.assert_allclose(np.stack(list(m.iter_frames(ts, chunk=4))), batch, atol=1e-12)


def test_power_curves_are_the_per_face_curves():
    """The power manifold only batches: its curve is each face's own curve."""
    keys, faces = load_keyframes(bundled_paths("limb"))
    m = MeshMorph(keys, faces, space="deformation")
    y = m.aligned_preshapes * m.sizes[:, None, None]
    d = face_frames(y, faces) @ np.linalg.inv(face_frames(y[0], faces))
    r, s = polar(d)
    ts = np.linspace(0, 4, 17)
    some = [0, 100, 4000]
    batched_r = interpolate(Power(SO3(), len(some)), r[:, some])(ts)
    batched_s = interpolate(Power(SPD(3, metric="euclidean"), len(some)), s[:, some])(ts)
    for i, f in enumerate(some):
        np.testing.assert_allclose(batched_r[:, i], interpolate(SO3(), r[:, f])(ts), atol=1e-13)
        np.testing.assert_allclose(batched_s[:, i], interpolate(Euclidean(3, 3), s[:, f])(ts),
                                   atol=1e-13)


def test_limb_keeps_edges_better_than_every_other_method():
    """Against the true in-betweens of the generated limb (held-out phases)."""
    keys, faces = load_keyframes(bundled_paths("limb"))
    e = edges(faces)
    taus = np.array([0.125, 0.375, 0.625, 0.875])
    v0, f0 = generate.limb_pose(0.0)
    truth = np.stack([generate.limb_pose(t, v0, f0)[0] @ generate.Y_UP for t in taus])
    ts = taus * 4
    err = {}
    for name, m in [("deformation", MeshMorph(keys, faces, space="deformation")),
                    ("kendall", MeshMorph(keys, faces, space="kendall")),
                    ("vertex-spline", VertexBlend(keys, faces, method="vertex-spline"))]:
        err[name] = np.abs(lengths(m.frames(ts), e) / lengths(truth, e) - 1).mean()
    assert err["deformation"] < 0.5 * err["kendall"] < err["vertex-spline"], err


def test_deformation_space_errors(generated):
    keys, faces = generated
    with pytest.raises(Exception, match="space"):
        MeshMorph(keys, faces, space="arap")
    m = MeshMorph(keys, faces, space="deformation")
    # one class per space: the Kendall morph's curves are not part of this one
    assert isinstance(m, DeformationMorph) and isinstance(m, MeshMorph)
    assert not isinstance(m, KendallMorph) and not hasattr(m, "shape_curve")
    assert not isinstance(m, SpanMorph)  # no fixed span: the exporter compresses
    assert isinstance(MeshMorph(keys, faces, space="kendall"), SpanMorph)
    assert m.shapes([0.5]).shape == (1, len(keys[0]), 3)
    assert "space='deformation'" in repr(m)


def test_the_two_thread_build_leaves_no_thread_and_hands_back_errors(generated, monkeypatch):
    """The field builds its stretch curve and factorisation in a second thread: none is left
    running afterwards (render workers are forked later), and an error raised there reaches
    the caller (auto then falls back to Kendall's space)."""
    import threading

    import morph.morphs.deformation as dm
    from morph.errors import DeformationSpaceError

    keys, faces = generated
    before = threading.active_count()
    MeshMorph(keys, faces, space="deformation")
    assert threading.active_count() == before

    def refuse(curve, tol=1e-12):
        assert threading.current_thread() is not threading.main_thread()
        raise DeformationSpaceError("stretches refused (test)")

    monkeypatch.setattr(dm, "_keep_positive", refuse)
    with pytest.raises(DeformationSpaceError, match="stretches refused"):
        MeshMorph(keys, faces, space="deformation")
    auto = MeshMorph(keys, faces)
    assert auto.space == "kendall" and "stretches refused" in auto.space_reason
    assert threading.active_count() == before


@pytest.mark.slow
@pytest.mark.parametrize(("method", "closed"), [("alpha", True), ("geodesic", False),
                                                ("optimal", True)],
                         ids=["alpha-closed", "geodesic-open", "optimal-closed"])
def test_fast_curve_evaluations_equal_the_generic_ones(method, closed):
    """Slerp de Casteljau on quaternions and the Bernstein form: the same curves as geodesic
    de Casteljau on SO(3)^F and SPD(3)^F; the normalised quaternion form agrees at the knots to
    first order."""
    keys, faces = load_keyframes(bundled_paths("limb"))
    m = MeshMorph(keys, faces, method=method, closed=closed, space="deformation")
    ts = np.linspace(m.times[0], m.times[-1], 29)
    field = m.deformation
    generic = field.rotation_curve.curve
    from morph.curves import PiecewiseBezier, QuaternionCurve
    from morph.curves.evaluators import QUATERNION_FORMS

    np.testing.assert_allclose(QuaternionCurve(generic)(ts), generic(ts), atol=1e-13)
    # inner quaternions from the knot velocities (products) or from the control matrices
    converted = PiecewiseBezier(generic.manifold, generic.times, generic.segments,
                                closed=generic.closed)
    assert (generic.knot_velocities is None) == (method == "geodesic")
    assert converted.knot_velocities is None
    for form in QUATERNION_FORMS:
        np.testing.assert_allclose(QuaternionCurve(converted, form)(ts),
                                   QuaternionCurve(generic, form)(ts), atol=1e-14)
    # The normalised quaternion Béziers used per face: the same rotations at the knots, the
    # same velocities there (so C1 wherever the slerp curve is), and close in between.
    fast = field.rotation_curve
    knots = m.times
    np.testing.assert_allclose(fast(knots), generic(knots), atol=1e-13)
    eps = 1e-6
    for t in knots[1:-1] if not closed else knots[:-1]:
        for side in (-1, 1):
            pair = np.array([t, t + side * eps])
            v_fast, v_gen = np.diff(fast(pair), axis=0), np.diff(generic(pair), axis=0)
            assert np.abs(v_fast - v_gen).max() <= 1e-5 * eps + 1e-3 * np.abs(v_gen).max()
    rel = np.swapaxes(fast(ts), -1, -2) @ generic(ts)
    angle = np.arccos(np.clip((np.trace(rel, axis1=-2, axis2=-1) - 1) / 2, -1, 1))
    assert angle.max() < 0.05  # radians (measured 0.021 on the limb)
    # The solve's right-hand sides from per-entry slabs equal the gradients laid out as columns.
    assert field.rotation_curve.large
    np.testing.assert_allclose(
        field.gradient_columns(ts),
        field.gradients(ts).transpose(1, 0, 2).reshape(-1, 3 * len(ts)), atol=1e-14)
    np.testing.assert_allclose(field.stretch_curve(ts), field.stretch_curve.curve(ts),
                               atol=1e-13)
    assert np.all(np.linalg.eigvalsh(field.stretch_curve(ts))[..., 0] > 0)


@pytest.mark.parametrize("noise", [0.0, 1e-27, -1e-27], ids=["exact", "plus", "minus"])
def test_faces_that_collapse_in_a_keyframe_follow_their_neighbours(generated, noise):
    """A face of exactly (or noise-level) zero area in one keyframe, its determinant +-1e-27 as
    in captured frames, at any scale: no error, the keyframes still reproduced, the frames
    finite; the same face collapsing the other way round in the next keyframe too."""
    keys, faces = generated
    keys = [k.copy() for k in keys]
    f = 5
    a, b, c = faces[f]
    for j, t in ((1, 0.5), (2, 0.25)):  # collapse face f: c onto the segment a-b
        keys[j][c] = (1 - t) * keys[j][a] + t * keys[j][b]
        keys[j][c, 0] += noise
    for scale in (1.0, 1e-6, 1e5):
        m = MeshMorph([k * scale for k in keys], faces, space="deformation")
        frames = m.frames(np.linspace(m.times[0], m.times[-1], 9))
        assert np.all(np.isfinite(frames))
        for j, key in enumerate(keys):
            assert rel(m.frame(m.times[j]), key * scale) <= 1e-9


def test_stretch_curves_that_would_overshoot_stay_positive_definite():
    """A strip squashed to 8% of its length and back, twice, with uneven times: the optimal
    curve through the stretches overshoots (its control points have eigenvalues down to
    about -9), so the knot velocities are shrunk until every control point is positive
    definite; the curve then stays positive definite and still passes through the keyframes."""
    from morph.curves import interpolate
    from morph.manifolds import SPD, Power

    xs = np.linspace(0, 4, 9)
    v = np.array([[x, y, 0.0] for x in xs for y in (0.0, 1.0)])
    faces = np.array([f for i in range(len(xs) - 1)
                      for f in ([2 * i, 2 * i + 2, 2 * i + 1], [2 * i + 1, 2 * i + 2, 2 * i + 3])])
    squash = (1.0, 0.08, 1.0, 0.08, 1.0)
    times = [0, 0.1, 3, 3.1, 6]
    stretches = np.stack([np.diag([s, 1.0, 1.0]) for s in squash])[:, None].repeat(len(faces), 1)
    raw = interpolate(Power(SPD(3, metric="euclidean"), len(faces)), stretches, times=times)
    assert min(np.linalg.eigvalsh(seg).min() for seg in raw.segments) < -1
    m = MeshMorph([v * [s, 1, 1] for s in squash], faces, space="deformation", times=times,
                  pose="fixed")
    s = m.deformation.stretch_curve(np.linspace(0, 6, 601))
    assert np.linalg.eigvalsh(s).min() > 0.05
    # In the strip's plane the keyframes' stretches are diag(s, 1) (the third axis is the
    # face frame's normal, scaled with the area).
    at_knots = m.deformation.stretch_curve(np.array(times, float))[..., :2, :2]
    np.testing.assert_allclose(at_knots, stretches[..., :2, :2], atol=1e-12)


def test_closed_form_polar_factors_equal_the_svd():
    """face_polar against the SVD of D = B(X) B(X0)^{-1} (scipy/LAPACK): random faces under
    random rotations (half-turns and reversed normals included), stretches from 1e-3 to 1e3
    and shears; R proper and R S = D, S symmetric positive definite."""
    rng = np.random.default_rng(7)
    n_faces, k = 400, 5
    x0 = rng.normal(size=(3 * n_faces, 3))
    faces = np.arange(3 * n_faces).reshape(-1, 3)
    keys = np.empty((k, len(x0), 3))
    for j in range(k):
        rot = Rotation.random(n_faces, random_state=j).as_matrix()
        rot[:10] = np.diag([1.0, -1.0, -1.0])  # half-turns: normals reversed
        scale = np.exp(rng.uniform(np.log(1e-3), np.log(1e3), size=(n_faces, 3)))
        shear = np.eye(3) + rng.normal(scale=0.5, size=(n_faces, 3, 3))
        m = rot @ (scale[:, :, None] * shear)
        m[np.linalg.det(m) < 0] *= -1  # a proper deformation, whatever the shear did
        keys[j] = np.einsum("fij,fvj->fvi", m, x0.reshape(n_faces, 3, 3)).reshape(-1, 3)
    r, s = face_polar(FaceBasis(x0, faces), FaceBasis(keys, faces))
    d = face_frames(keys, faces) @ np.linalg.inv(face_frames(x0, faces))
    r2, s2 = polar(d)  # LAPACK's SVD
    np.testing.assert_allclose(r, r2, atol=1e-9)
    np.testing.assert_allclose(s, s2, atol=1e-9 * np.abs(d).max())
    np.testing.assert_allclose(np.linalg.det(r), 1.0, atol=1e-12)
    size = np.abs(d).max(axis=(-2, -1))
    assert (np.abs(r @ s - d).max(axis=(-2, -1)) <= 1e-12 * size).all()
    np.testing.assert_allclose(s, np.swapaxes(s, -1, -2), atol=0)
    assert np.linalg.eigvalsh(s).min() > 0


def _twisted_tube():
    """A tube whose top fifth turns by a half-turn: the deformation space refuses it."""
    v, f = small_tube(12, 30)
    twisted = v.copy()
    top = v[:, 2] > 1.6
    twisted[top] = Rotation.from_rotvec([0, 0, np.pi]).apply(v[top])
    return [v, twisted], f


def test_auto_space_is_deformation_where_it_accepts_the_keyframes_else_kendall():
    """space='auto' (the default): the deformation morph, equal to asking for it, with the
    figures it accepted by; Kendall's morph, equal to asking for it, where the deformation
    space refuses (half-turns), with the refusal as the reason; the same choice every time."""
    keys, faces = load_keyframes(bundled_paths("limb"))
    auto = MeshMorph(keys, faces)
    asked = MeshMorph(keys, faces, space="deformation")
    assert isinstance(auto, DeformationMorph) and auto.space == "deformation"
    assert "accepts" in auto.space_reason and "119°" in auto.space_reason
    assert asked.space_reason == "asked for"
    ts = np.linspace(0, 4, 9)
    np.testing.assert_array_equal(auto.frames(ts), asked.frames(ts))
    assert MeshMorph(keys, faces).space_reason == auto.space_reason  # reproducible
    keys, faces = _twisted_tube()
    auto = MeshMorph(keys, faces)
    assert isinstance(auto, KendallMorph)
    assert auto.space_reason.startswith("the deformation space refuses these keyframes")
    assert "half-turn" in auto.space_reason
    np.testing.assert_array_equal(auto.frames([0.3, 0.7]),
                                  MeshMorph(keys, faces, space="kendall").frames([0.3, 0.7]))
    with pytest.raises(KeyframeError, match="half-turn"):
        MeshMorph(keys, faces, space="deformation")  # asked for: the error, not a fallback
    once = MeshMorph((k for k in keys), faces)  # keyframes that can be read only once
    assert once.space == "kendall" and len(once.keyframes) == 2


def test_info_recommends_what_auto_chooses(tmp_path, capsys):
    """`morph info` names the space --space auto morphs in and the figures it chose by, for
    keyframes the deformation space accepts and for ones it refuses; --json the same."""
    import json

    import trimesh

    from morph.cli import main

    keys, faces = _twisted_tube()
    twisted = []
    for j, k in enumerate(keys):
        twisted.append(tmp_path / f"t{j}.ply")
        trimesh.Trimesh(k, faces, process=False).export(twisted[-1])
    for paths, expected in ((bundled_paths("limb"), "deformation"), (twisted, "kendall")):
        chosen = MeshMorph.from_files(paths)
        assert chosen.space == expected
        assert main(["info", *map(str, paths)]) == 0
        out = capsys.readouterr().out
        assert (f"Space (--space auto, the default): {expected}, because "
                f"{chosen.space_reason}") in out
        assert main(["info", *map(str, paths), "--json"]) == 0
        doc = json.loads(capsys.readouterr().out)
        assert doc["suggested_space"] == expected and doc["space_reason"] == chosen.space_reason
        gif = tmp_path / f"{expected}.gif"
        assert main(["animate", *map(str, paths), "-o", str(gif), "--frames", "3",
                     "--size", "32x32"]) == 0
        line = capsys.readouterr().out
        assert f", {expected} space" in line
        assert ("refuses" in line) == (expected == "kendall")


def test_a_build_beyond_the_memory_is_refused_and_auto_falls_back(monkeypatch):
    """The deformation space needs ~1.5 kB per face and keyframe: beyond half the machine's
    memory it is refused up front (one line naming the estimate), and space='auto' morphs in
    Kendall's space instead."""
    import morph.morphs.deformation_morph as dm
    from morph.errors import DeformationSpaceError

    keys, faces = load_keyframes(bundled_paths("limb"))
    need = dm.BUILD_BYTES_PER_FACE * len(keys) * len(faces)
    monkeypatch.setattr(dm, "physical_memory", lambda: need)  # half of it is the limit
    with pytest.raises(DeformationSpaceError, match=r"would need about .* of memory for 5 "
                       r"keyframes of 6,144 faces") as err:
        MeshMorph(keys, faces, space="deformation")
    assert "\n" not in str(err.value)
    auto = MeshMorph(keys, faces)
    assert auto.space == "kendall" and "memory" in auto.space_reason
    monkeypatch.setattr(dm, "physical_memory", lambda: 2 * need + 1)
    assert MeshMorph(keys, faces).space == "deformation"


def test_info_closed_judges_the_turn_back_to_the_first_keyframe(tmp_path, capsys):
    """A tube's top turning by 108.75° and again are accepted as an open morph and refused as
    a loop (after the global alignment the last and the first keyframe's top faces differ by
    nearly a half-turn): `morph info --closed` says what `animate --closed` takes."""
    import trimesh

    from morph.cli import main

    v, f = small_tube(12, 30)
    top = v[:, 2] > 1.6
    paths = []
    for j, angle in enumerate(np.radians([0.0, 108.75, 217.5])):
        key = v.copy()
        key[top] = Rotation.from_rotvec([0, 0, angle]).apply(v[top])
        paths.append(tmp_path / f"k{j}.ply")
        trimesh.Trimesh(key, f, process=False).export(paths[-1])
    for closed, expected in ((False, "deformation"), (True, "kendall")):
        flags = ["--closed"] if closed else []
        assert MeshMorph.from_files(paths, closed=closed).space == expected
        assert main(["info", *map(str, paths), *flags]) == 0
        assert f"Space (--space auto, the default): {expected}, " in capsys.readouterr().out
        gif = tmp_path / f"{expected}.gif"
        assert main(["animate", *map(str, paths), *flags, "-o", str(gif), "--frames", "3",
                     "--size", "32x32"]) == 0
        assert f", {expected} space" in capsys.readouterr().out
