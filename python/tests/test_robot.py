"""The generic model of a robot description from Python (wmrid.Robot)."""
import numpy as np
import pytest

import wmrid


@pytest.mark.parametrize("path", ["datasets/concic3/nominal.yaml", "datasets/robots/tricycle.yaml",
                                  "datasets/robots/differential_drive.yaml", "datasets/robots/omni.yaml",
                                  "datasets/robots/skid_steer_4w.yaml"])
def test_mass_matrix_is_symmetric_positive_definite_and_inverse_undoes_forward(path):
    r = wmrid.Robot(path)
    n = len(r.speed_names)
    q = {"steer_rad": [0.1] * len(r.unit_names)}
    M = r.mass_matrix(q)
    assert M.shape == (n, n)
    assert np.allclose(M, M.T, rtol=0, atol=1e-12 * np.abs(M).max())
    assert np.all(np.linalg.eigvalsh(M) > 0)
    rng = np.random.default_rng(3)
    u = list(rng.uniform(-0.3, 0.3, n))
    currents = list(rng.uniform(-3, 3, len(r.motor_names)))
    # forward, then inverse: the currents the inverse gives (minimum norm when over-actuated)
    # produce the same motion, and the speeds no motor acts on have no residual.
    u_dot = r.forward_dynamics(q, u, currents)
    inv = r.inverse_dynamics(q, u, list(u_dot))
    assert len(inv["current_A"]) == len(r.motor_names)
    assert np.allclose(inv["residual"], 0, atol=1e-9)
    again = r.forward_dynamics(q, u, list(inv["current_A"]))
    assert np.allclose(again, u_dot, rtol=1e-9, atol=1e-9)
    loads = r.wheel_loads(q, u, list(u_dot))
    assert [d["unit"] for d in loads] == r.unit_names


def test_concic3_speeds_are_named_and_the_loads_at_rest_carry_the_weight():
    r = wmrid.Robot("datasets/concic3/nominal.yaml")
    assert r.speed_names[:2] == ["u1_forward_mps", "u6_yaw_radps"]
    n = len(r.speed_names)
    loads = r.wheel_loads({}, [0.0] * n, [0.0] * n)
    total = sum(d["vertical_N"] for d in loads)
    assert total > 1000  # about 2 kN for CONCIC III with its load: the weight, not zero


def test_a_wrong_number_of_speeds_is_a_value_error():
    r = wmrid.Robot("datasets/robots/tricycle.yaml")
    with pytest.raises(ValueError, match="speed_names"):
        r.mass_matrix({})  # fine
        r.forward_dynamics({}, [0.0], [0.0] * len(r.motor_names))


def test_a_missing_description_raises_input_error():
    with pytest.raises(wmrid.InputError):
        wmrid.Robot("datasets/robots/no_such_robot.yaml")
