"""Figure helpers (stratotrack.plotting): each returns a Figure with the expected axes,
labelled axes (with units) and labelled lines, drawing the result's own arrays."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import stratotrack as st  # noqa: E402
from stratotrack.plot import figures as plotting  # noqa: E402


@pytest.fixture(scope="module")
def res_a():
    return st.Simulator(st.paper_scenario("ii")).run(t_final_s=3.0, dt_s=1e-3, record_every=10)


@pytest.fixture(scope="module")
def res_pid():
    return st.Simulator(st.paper_scenario("pid")).run(t_final_s=3.0, dt_s=1e-3, record_every=10)


@pytest.fixture(scope="module")
def res_diverged():
    with pytest.raises(st.DivergenceError) as info:
        st.Simulator(st.paper_scenario("pid", pid_mode="actuator")).run(t_final_s=3.0, dt_s=1e-3, record_every=10)
    return info.value.partial


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _data_axes(fig):
    return [a for a in fig.axes if a.get_visible()]


def _labelled_lines(ax):
    return [ln for ln in ax.get_lines() if not ln.get_label().startswith("_")]


def _has_unit(label):
    return "(" in label and label.rstrip().endswith(")")


def test_path_3d(res_a):
    fig = plotting.plot_path_3d(res_a)
    assert isinstance(fig, Figure)
    (ax,) = fig.axes
    assert ax.name == "3d"
    assert "(m)" in ax.get_xlabel() and "(m)" in ax.get_ylabel() and "(m)" in ax.get_zlabel()
    labels = [ln.get_label() for ln in _labelled_lines(ax)]
    assert "reference" in labels and "airship (ii-A)" in labels
    assert ax.get_legend() is not None
    # altitude axis is -z_D; the airship line draws the recorded positions
    line = next(ln for ln in ax.get_lines() if ln.get_label() == "airship (ii-A)")
    xs, ys, zs = line.get_data_3d()
    np.testing.assert_array_equal(xs, res_a.x[:, 3])
    np.testing.assert_array_equal(zs, -res_a.x[:, 5])


def test_path_3d_into_given_axes_and_rejects_2d(res_a):
    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    assert plotting.plot_path_3d(res_a, ax=ax) is fig
    with pytest.raises(ValueError):
        plotting.plot_path_3d(res_a, ax=plt.figure().add_subplot())


@pytest.mark.parametrize("helper, sl, left_units, right_units, names", [
    (plotting.plot_attitude_errors, slice(0, 3), "(rad)", "(rad/s)", ("phi", "p", "theta", "q", "psi", "r")),
    (plotting.plot_position_errors, slice(3, 6), "(m)", "(m/s)", ("x", "u", "y", "v", "z", "w")),
])
def test_error_figures(res_a, helper, sl, left_units, right_units, names):
    fig = helper(res_a)
    axs = _data_axes(fig)
    assert len(axs) == 6
    for k, a in enumerate(axs):
        assert a.get_ylabel().endswith(left_units if k % 2 == 0 else right_units)
        assert names[k] in a.get_ylabel()
        (line,) = _labelled_lines(a)
        assert "error" in line.get_label()
        assert a.get_legend() is not None
    for a in axs[-2:]:
        assert a.get_xlabel() == "time t (s)"
    # left column: z1 components; right column: body-rate errors y - y_ref
    z1, dy = res_a.z1[:, sl], (res_a.y - res_a.y_ref)[:, sl]
    for row in range(3):
        np.testing.assert_array_equal(_labelled_lines(axs[2 * row])[0].get_ydata(), z1[:, row])
        np.testing.assert_array_equal(_labelled_lines(axs[2 * row + 1])[0].get_ydata(), dy[:, row])


def test_error_figures_log_and_z2(res_a):
    fig = plotting.plot_position_errors(res_a, log=True, rates="z2")
    axs = _data_axes(fig)
    assert all(a.get_yscale() == "log" for a in axs)
    expect = np.abs(res_a.z2[:, 3])
    expect[expect == 0] = np.nan  # exact zeros cannot be drawn on a log axis
    np.testing.assert_allclose(_labelled_lines(axs[1])[0].get_ydata(), expect)
    with pytest.raises(ValueError):
        plotting.plot_attitude_errors(res_a, rates="nope")


def test_error_figure_into_given_axes(res_a):
    fig, axs = plt.subplots(3, 2)
    assert plotting.plot_attitude_errors(res_a, ax=axs) is fig
    with pytest.raises(ValueError):
        plotting.plot_attitude_errors(res_a, ax=axs[:2])


@pytest.mark.parametrize("indices, n", [(None, 8), ((0, 1, 2), 3), ((3, 4, 5), 3), ((6, 7), 2)])
def test_estimates(res_a, indices, n):
    fig = plotting.plot_estimates(res_a, indices=indices)
    axs = _data_axes(fig)
    assert len(axs) == n
    idx = list(range(8)) if indices is None else list(indices)
    for a, i in zip(axs, idx):
        lines = _labelled_lines(a)
        est = next(ln for ln in lines if ln.get_label().startswith("estimate"))
        true = next(ln for ln in lines if ln.get_label() == "true value")
        assert true.get_linestyle() == "--"
        np.testing.assert_array_equal(est.get_ydata(), res_a.theta_est[:, i])
        assert np.all(np.asarray(true.get_ydata(), dtype=float) == res_a.theta_true[i])
        assert _has_unit(a.get_ylabel()) and "kg" in a.get_ylabel()
        # both the estimate and the true value are inside the view
        lo, hi = a.get_ylim()
        assert lo <= res_a.theta_true[i] <= hi
        assert lo <= res_a.theta_est[-1, i] <= hi
    with pytest.raises(ValueError):
        plotting.plot_estimates(res_a, indices=(8,))


def test_comparison(res_a, res_pid, res_diverged):
    fig = plotting.plot_comparison({"ii-A": res_a, "pid-acceleration": res_pid, "pid-actuator": res_diverged})
    axs = _data_axes(fig)
    assert len(axs) == 4
    assert all(a.get_yscale() == "log" for a in axs)
    assert all(_has_unit(a.get_ylabel()) or "int" in a.get_ylabel() for a in axs)
    labels = [ln.get_label() for ln in _labelled_lines(axs[0])]
    assert "ii-A" in labels and "pid-acceleration" in labels
    assert any(lab.startswith("pid-actuator (diverged at") for lab in labels)
    np.testing.assert_allclose(_labelled_lines(axs[0])[0].get_ydata(), np.linalg.norm(res_a.z1[:, 3:], axis=1))
    # the paper's energy figures are marked in the energy panel
    assert any("4.334e+09" in ln.get_label() for ln in _labelled_lines(axs[3]))
    assert any("4.385e+09" in ln.get_label() for ln in _labelled_lines(axs[3]))
    # a sequence of results works too (names from the scenarios)
    fig2 = plotting.plot_comparison([res_a, res_pid])
    assert [ln.get_label() for ln in _labelled_lines(_data_axes(fig2)[0])][:2] == ["ii-A", "pid-acceleration"]


def test_actuators(res_a):
    fig = plotting.plot_actuators(res_a)
    axs = _data_axes(fig)
    assert len(axs) == 3
    assert axs[0].get_ylabel() == "thrust (N)" and axs[1].get_ylabel() == "vectoring angle (deg)"
    act = res_a.actuators
    l0 = _labelled_lines(axs[0])
    assert [ln.get_label() for ln in l0] == ["$F_1$", "$F_2$"]
    np.testing.assert_allclose(l0[0].get_ydata(), act[:, 0])
    y = np.asarray(_labelled_lines(axs[1])[1].get_ydata(), dtype=float)
    # wrapped into (-180, 180], the line broken (NaN) where it wraps
    np.testing.assert_allclose(y[np.isfinite(y)], np.degrees(act[:, 3]))


def test_overview_is_res_plot(res_a, res_diverged):
    fig = res_a.plot()
    assert isinstance(fig, Figure)
    axs = fig.axes
    assert len(axs) == 6 and axs[0].name == "3d"
    for a in axs[1:]:
        assert a.get_xlabel() == "time t (s)" and a.get_ylabel()
        assert _labelled_lines(a)
    # a partial (diverged) result plots too
    assert isinstance(res_diverged.plot(), Figure)


def test_long_runs_are_thinned_for_drawing():
    res = st.Simulator(st.paper_scenario("pid")).run(t_final_s=30.0, dt_s=1e-3, record_every=1)
    assert res.n > plotting.MAX_POINTS
    fig = plotting.plot_position_errors(res)
    line = _labelled_lines(_data_axes(fig)[0])[0]
    t = line.get_xdata()
    assert len(t) <= plotting.MAX_POINTS + 1
    assert t[0] == res.t[0] and t[-1] == res.t[-1]
    # the drawn points are recorded samples
    k = np.searchsorted(res.t, t)
    np.testing.assert_array_equal(line.get_ydata(), res.z1[k, 3])
