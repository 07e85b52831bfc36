"""The claws pressing on the pipe under the hydraulic drive: the clamping force rises with the pressure."""

import dataclasses

import numpy as np
import pytest

from pipeclamp.contact.dynamics import contact_model
from pipeclamp.drive import simulate_valve
from pipeclamp.drive.plant import Plant
from pipeclamp.drive.run import contact_along


def reach_time(h, pipe="5in"):
    """The time the master's pump (its flow over the bore) takes the rod to the pipe, s."""
    return (h.contact(pipe).s_contact - h.stroke[0]) / (h.pump_flow / h.cylinder.bore_area)


@pytest.fixture(scope="module")
def master_run(design):
    h = design.hand("master")
    return simulate_valve(h, 1.0, duration=reach_time(h) + 0.4, dt=1e-3, pipe="5in")


def test_the_valve_closes_the_claws_and_the_pressure_clamps(design, master_run):
    h = design.hand("master")
    c = master_run.summary()["contact"]
    # the pump limits the speed: the rod reaches the pipe about when its flow has filled the bore that far
    assert c["t_contact_s"] is not None and 0.0 < c["t_contact_s"] < reach_time(h) + 0.1
    assert c["s_contact_m"] == pytest.approx(h.contact("5in").s_contact, rel=1e-12)
    # at rest against the pipe the bore is at the supply port's pressure (no flow through the open valve);
    # the dead-headed pump de-strokes and its compensator's bleed brings the supply back to the
    # compensator's setting, within its droop (pipeclamp_derive.drive.COMPENSATOR_BLEED), never to the relief
    from pipeclamp_derive.drive import COMPENSATOR_BLEED

    p_b = master_run.state("p_bore")[-1]
    assert p_b == pytest.approx(master_run.state("p_supply")[-1], rel=1e-4)
    b = COMPENSATOR_BLEED
    settled = h.hydraulics.supply_pressure * (1 - 0.01 * b / (1 + b))
    assert p_b == pytest.approx(settled, rel=2e-3) and p_b < h.hydraulics.relief_pressure
    # the static clamp of that cylinder force (rigid contact, virtual work): the compliant contact is
    # within its overlap's share of the geometry
    static = h.clamp("5in", force=c["cylinder_force_final_N"]).clamp_force
    assert c["final_clamp_force_N"] == pytest.approx(static, rel=2e-3)
    assert master_run.state("s")[-1] < h.stroke[1]  # the pipe, not the end stop, holds the rod


@pytest.mark.slow
def test_a_stiffer_contact_comes_closer_to_the_rigid_static_clamp(design, master_run):
    h = design.hand("master")
    soft = master_run.summary()["contact"]
    plant = Plant(h)
    stiff = dataclasses.replace(contact_model(h, "5in"), stiffness=1e10)
    T = reach_time(h) + 0.4
    grid = np.linspace(0.0, T, int(round(T * 1000)) + 1)
    integ = plant.integrator(grid[1:], contact=stiff)
    z = np.asarray(integ(x0=np.append(plant.pack(plant.initial_state()), 0.0), p=[1.0, 0.0])["xf"])
    from pipeclamp.drive.plant import INTEGRALS, STATE

    X, _ = plant.unpack(z[: len(STATE) + len(INTEGRALS)])
    info = contact_along(h, stiff, grid[1:], X, z[-1] * plant.energy_scale)
    force = plant.outputs(X[-1:], np.ones(1), info["arrays"]["contact_moment"][-1:])["force"][0]
    rigid = h.clamp("5in", force=force).clamp_force
    e_soft = abs(soft["final_clamp_force_N"] - h.clamp("5in", force=soft["cylinder_force_final_N"]).clamp_force)
    e_stiff = abs(info["final_clamp_force_N"] - rigid)
    assert e_stiff < e_soft / 20  # the error falls like the overlap, 1/k


def test_the_pipe_takes_the_moments_work_as_its_energy_and_loss(master_run):
    c = master_run.summary()["contact"]
    stored_and_lost = c["contact_energy_J"] + c["contact_loss_J"]
    assert stored_and_lost > 0
    assert -master_run.integral("moment_work")[-1] == pytest.approx(stored_and_lost, rel=1e-6)
    cols = master_run.columns()
    assert cols["clamp_force"][0] == 0.0 and cols["clamp_force"][-1] > 0


def test_a_pipe_out_of_reach_is_one_line(design):
    from pipeclamp.errors import InfeasibleError

    with pytest.raises(InfeasibleError, match="reach"):
        simulate_valve(design.hand("master"), 1.0, duration=0.2, pipe=0.5)
