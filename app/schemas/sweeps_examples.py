"""/v1/sweeps request examples (the OpenAPI document and the docs show them)."""

SWEEP_EXAMPLES = {
    "tip_off": {
        "summary": "Inertia uncertainty and tip-off rates: P(within 10 deg of LVLH over 10 orbits)",
        "value": {
            "inertia_kg_m2": [100.0, 200.0, 250.0],
            "orbit": {"altitude_km": 500.0},
            "distributions": {
                "inertia_x_kg_m2": {"kind": "normal", "std": 5.0},
                "inertia_y_kg_m2": {"kind": "normal", "std": 5.0},
                "inertia_z_kg_m2": {"kind": "normal", "std": 5.0},
                "alpha_dot_x_rad_s": {"kind": "normal", "std": 5e-5},
                "alpha_dot_y_rad_s": {"kind": "normal", "std": 5e-5},
                "alpha_dot_z_rad_s": {"kind": "normal", "std": 5e-5},
            },
            "duration": {"orbits": 10},
            "runs": 10000,
            "seed": 1,
            "threshold_deg": 10,
        },
    },
    "grid": {
        "summary": "A grid of pitch angles, 100 runs each with random roll",
        "value": {
            "inertia_kg_m2": [100.0, 200.0, 250.0],
            "orbit": {"altitude_km": 500.0},
            "distributions": {
                "alpha_z_deg": {"kind": "grid", "values": [0, 10, 20, 30, 40]},
                "alpha_x_deg": {"kind": "uniform", "low": -5, "high": 5},
            },
            "runs": 100,
        },
    },
}


