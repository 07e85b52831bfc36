"""The hydraulic drive's state, inputs, parameters and bookkeeping outputs (:mod:`.drive`), as
names, units and meanings: what the code generators need of the drive without SymPy."""

#: What the input ``moment`` is, in every program that takes it (the state program, the drive, its
#: feedforward, the FMUs), and so in every header, README and model description written from them.
MOMENT_MEANING = ("moment M on each arm, a generalized force -M on phi1 (Eq. 9): M > 0 turns the arm toward "
                  "decreasing phi1, which assists the extension where phi1 falls as s grows")

#: The state vector: (name, unit, meaning).
STATES = (
    ("s", "m", "piston-rod coordinate along the cylinder axis, increasing as the rod extends"),
    ("sdot", "m/s", "piston-rod speed ds/dt"),
    ("spool", "1", "spool position, +-1 fully open (u > 0: supply to bore, annulus to tank)"),
    ("spool_rate", "1/s", "spool speed d(spool)/dt"),
    ("p_supply", "Pa", "pressure at the valve's supply port (constant p_s without a pump flow limit)"),
    ("p_bore", "Pa", "pressure in the bore (cap-side) chamber"),
    ("p_annulus", "Pa", "pressure in the annulus (rod-side) chamber"),
    ("q_pump", "m^3/s", "flow the pressure-compensated pump delivers (0 and constant without a pump flow limit)"),
    ("p_line_bore", "Pa", "pressure at the valve's end of the bore-side hose (the bore pressure without hoses)"),
    ("p_line_annulus", "Pa", "pressure at the valve's end of the annulus-side hose (the annulus pressure without hoses)"),
)
#: The inputs besides the state: (name, unit, meaning).
INPUTS = (
    ("u", "1", "valve command, clipped to [-1, 1]; > 0 extends the rod"),
    ("moment", "N*m", MOMENT_MEANING),
)
#: The drive's parameters after the loop's and the equivalent model's: (name, unit, meaning).
PARAMS = (
    ("A_bore", "m^2", "piston area on the bore side"),
    ("A_annulus", "m^2", "piston area on the annulus side"),
    ("s_min", "m", "stroke start (end stop)"),
    ("s_max", "m", "stroke end (end stop)"),
    ("V0_bore", "m^3", "bore-side oil volume at s = s_min (cylinder and ports; hoses of their own: V_line)"),
    ("V0_annulus", "m^3", "annulus-side oil volume at s = s_max (cylinder and ports)"),
    ("beta", "Pa", "effective bulk modulus of the oil in the cylinder, the valve block and the supply line"),
    ("p_s", "Pa", "supply pressure: the pump compensator's setting (the ideal source's pressure without a pump)"),
    ("p_t", "Pa", "tank (return) pressure"),
    ("p_relief", "Pa", "relief pressure of the chambers and the supply port"),
    ("bandwidth", "Hz", "spool natural frequency"),
    ("zeta", "1", "spool damping ratio"),
    ("Q_rated", "m^3/s", "rated flow of one open edge at dp_rated"),
    ("dp_rated", "Pa", "rated pressure drop of one edge"),
    ("p_lam", "Pa", "pressure drop below which an edge's flow turns laminar"),
    ("G_center", "m^3/(s*Pa)", "laminar leakage conductance of each valve edge"),
    ("G_leak", "m^3/(s*Pa)", "internal leakage conductance of the cylinder, bore to annulus"),
    ("F_coulomb", "N", "seal friction, Coulomb level"),
    ("F_breakaway", "N", "seal friction at rest (the Stribeck rise)"),
    ("v_stribeck", "m/s", "Stribeck velocity of the seal friction"),
    ("b_viscous", "N*s/m", "viscous seal friction"),
    ("Q_pump", "m^3/s", "largest flow of the pressure-compensated pump (0: an ideal supply at p_s)"),
    ("V_supply", "m^3", "oil volume of the supply line from the pump to the valve (with a pump)"),
    ("G_relief", "m^3/(s*Pa)", "conductance of an open relief valve"),
    ("G_check", "m^3/(s*Pa)", "conductance of an open anti-cavitation check valve"),
    ("k_stop", "N/m", "stiffness of the rod's end stops"),
    ("v_stop", "m/s", "Hunt-Crossley damping velocity of the end stops"),
    ("tau_pump", "s", "time constant of the pump's first-order response to its compensator"),
    ("V_acc", "m^3", "gas volume of the supply's accumulator at its precharge (0: none)"),
    ("p_precharge", "Pa", "gas precharge pressure of the accumulator"),
    ("n_poly", "1", "polytropic exponent of the accumulator's gas"),
    ("V_line", "m^3", "oil volume of each hose between the valve and a chamber (0: no hoses)"),
    ("beta_line", "Pa", "effective bulk modulus of a hose: its oil in series with its wall's compliance"),
    ("R_line", "Pa*s/m^3", "laminar resistance of a hose, 128 mu L / (pi d^4) (Hagen-Poiseuille)"),
    ("k_line", "Pa*s^2/m^6", "turbulent resistance of a hose's fittings, xi rho / (2 A^2)"),
)
#: Bookkeeping outputs of the right-hand side besides the state derivative: (name, unit, meaning).
AUX = (
    ("sddot", "m/s^2", "piston-rod acceleration"),
    ("force", "N", "cylinder force p_bore*A_bore - p_annulus*A_annulus - F_seal"),
    ("seal_force", "N", "seal friction force, opposing the rod speed"),
    ("stop_force", "N", "end-stop force on the rod, positive toward increasing s"),
    ("q_bore", "m^3/s", "net oil flow into the bore chamber (valve, leakage, relief, check valve)"),
    ("q_annulus", "m^3/s", "net oil flow into the annulus chamber"),
    ("qc_bore", "m^3/s", "compression flow of the bore chamber, V_bore/beta * dp_bore/dt"),
    ("qc_annulus", "m^3/s", "compression flow of the annulus chamber"),
    ("q_supply", "m^3/s", "flow out of the valve's supply port"),
    ("q_tank", "m^3/s", "flow into the tank"),
    ("q_line_bore", "m^3/s", "flow through the bore-side hose toward the chamber"),
    ("q_line_annulus", "m^3/s", "flow through the annulus-side hose toward the chamber"),
    ("power_supply", "W", "hydraulic power from the supply, p_supply*q_supply - p_t*q_tank"),
    ("power_throttling", "W", "power lost in every restriction: valve edges, hoses, leakages, relief and check valves"),
    ("power_piston", "W", "power to the piston, (p_bore*A_bore - p_annulus*A_annulus)*sdot"),
    ("power_seal", "W", "power lost in seal friction, F_seal*sdot"),
    ("power_compression", "W", "power stored compressing the oil of the chambers and hoses, sum of p*C*dp/dt"),
    ("power_stop", "W", "power of the end-stop force on the rod"),
    ("power_moment", "W", "power of the moments on the arms, -claws*moment*dphi1/dt"),
    ("m_eq", "kg", "equivalent mass at the rod, claws*J1*g0^2 + m_rod"),
    ("omega_h", "rad/s", "hydraulic natural frequency sqrt((A_bore^2/C_bore + A_annulus^2/C_annulus)/m_eq), "
                         "C = V/beta + V_line/beta_line each side"),
)
