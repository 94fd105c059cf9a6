// _constants.js - GENERATED from Python by `python -m lessonkit.widgets._contract`; do not edit by hand.
// The tables the widgets share with lessonkit: state order, palette, scenario constants, trait ranges.
// tests/widgets/test_contract.py fails when this file is out of date.

export const STATE_ORDER = [
  "x",
  "vx",
  "y",
  "vy"
];

export const JS_STATE_ORDER = [
  "x",
  "y",
  "vx",
  "vy"
];

export const PALETTE = {
  "truth": "#14847a",
  "honest": "#e07b28",
  "overconfident": "#7b3fa0",
  "underconfident": "#3a6fb0",
  "measurement": "#8a8f98",
  "band": "#d9dde3",
  "alarm": "#c62828",
  "ink": "#1f2933"
};

export const NEUTRALS = {
  "white": "#ffffff",
  "muted": "#4b5563",
  "grid": "#eef0f3",
  "panel": "#f6f7f9",
  "panel_hover": "#eceef2",
  "hidden": "#f3f4f6",
  "paper": "#fafbfc",
  "shade": "#e6e9ee",
  "alarm_tint": "#fdecea",
  "lamp_off": "#cfd3da"
};

export const WIDGET_CONSTANTS = {
  "anatomy": {
    "REGIMES": {
      "steady": "Steady",
      "turns": "Spikes in turns",
      "drift": "Slow drift",
      "transient": "Transient, reconverges"
    },
    "TRACK": {
      "straight": 60.0,
      "radius": 20.0,
      "speed": 10.0
    }
  },
  "nis_monitor": {
    "MODEL": {
      "dt": 1.0,
      "q": 0.01,
      "rA": 1.0,
      "rB": 1.0,
      "P0": [
        [
          4.0,
          0.0
        ],
        [
          0.0,
          1.0
        ]
      ],
      "v0": 1.0
    },
    "JAM_RAMP": 100,
    "WEAVE_PERIOD": 40.0,
    "FAULTS": {
      "none": {
        "label": "none (honest stream)",
        "trait": null,
        "step": null
      },
      "bias": {
        "label": "bias on GPS",
        "trait": "bias_m",
        "step": 0.1
      },
      "noise": {
        "label": "GPS noise-scale jump",
        "trait": "noise_factor",
        "step": 0.1
      },
      "jamming": {
        "label": "GPS jamming (noise ramps up)",
        "trait": "jam_factor",
        "step": 0.1
      },
      "dropout": {
        "label": "dropout (fixes lost)",
        "trait": "dropout_fraction",
        "step": 0.01
      },
      "manoeuvre": {
        "label": "unmodelled manoeuvre",
        "trait": "weave_accel",
        "step": 0.01
      }
    }
  },
  "crlb_race": {
    "TRUE_VALUE": 3.0,
    "N_GRID": [
      1,
      2,
      3,
      4,
      5,
      6,
      7,
      8,
      9,
      10,
      11,
      12,
      14,
      16,
      18,
      20,
      23,
      25,
      28,
      32,
      36,
      40,
      45,
      50,
      56,
      63,
      71,
      80,
      90,
      100,
      112,
      125,
      141,
      158,
      178,
      200
    ],
    "ESTIMATORS": [
      "mean",
      "first10",
      "median"
    ]
  },
  "campaign": {
    "SCENARIO": {
      "dt": 1.0,
      "q": 0.1,
      "r": 1.0,
      "steps": 40,
      "qB": 0.2,
      "x0": [
        0,
        0,
        1,
        1
      ],
      "p0": [
        4,
        4,
        1,
        1
      ]
    }
  },
  "trajectory_xray": {
    "LOOP": {
      "straight_x": 14.0,
      "straight_y": 6.0,
      "radius": 3.0,
      "intervals": 60
    },
    "ZIGZAG_M": 0.2,
    "DRIFT_PER_M": 0.1,
    "MODES": [
      "zigzag",
      "drift",
      "mixed"
    ],
    "PATHS": [
      "loop",
      "straight"
    ],
    "ALIGNMENTS": [
      "none",
      "se",
      "sim"
    ]
  },
  "honest_meter": {
    "BATCH": 20,
    "PUBLISH_AT": 0.9,
    "MAX_BATCHES": 20000
  },
  "lab": {
    "INITIAL_STATE": {
      "x": 0.0,
      "y": 0.0,
      "vx": 4.0,
      "vy": 1.5
    },
    "INITIAL_VARIANCE": {
      "x": 4.0,
      "y": 4.0,
      "vx": 1.0,
      "vy": 1.0
    }
  }
};

export const TRAIT_RANGES = {
  "the_lie": {
    "sigma_b": {
      "min": 0.01,
      "max": 1.0
    }
  },
  "anatomy": {
    "envelope": {
      "min": 0.2,
      "max": 3.0
    },
    "regime": {
      "values": [
        "steady",
        "turns",
        "drift",
        "transient"
      ]
    }
  },
  "distribution": {
    "worst_rmse": {
      "min": 0.2,
      "max": 8.0
    }
  },
  "nees_prober": {
    "p_scale": {
      "min": 0.1,
      "max": 10.0
    },
    "rho": {
      "min": -0.9,
      "max": 0.9
    },
    "seed": {
      "min": 0
    }
  },
  "nis_monitor": {
    "bias_m": {
      "min": 0.0,
      "max": 6.0
    },
    "cursor": {
      "min": 1
    },
    "dropout_fraction": {
      "min": 0.0,
      "max": 1.0
    },
    "fault": {
      "values": [
        "none",
        "bias",
        "noise",
        "jamming",
        "dropout",
        "manoeuvre"
      ]
    },
    "fault_step": {
      "min": 0
    },
    "jam_factor": {
      "min": 1.0,
      "max": 10.0
    },
    "noise_factor": {
      "min": 1.0,
      "max": 6.0
    },
    "weave_accel": {
      "min": 0.0,
      "max": 1.0
    },
    "window": {
      "min": 5,
      "max": 200
    }
  },
  "crlb_race": {
    "n": {
      "min": 1,
      "max": 200
    },
    "shown_dataset": {
      "min": 0
    },
    "sigma": {
      "min": 0.5,
      "max": 4.0
    }
  },
  "campaign": {
    "mismatch": {
      "min": 0.1,
      "max": 10.0
    },
    "runs": {
      "min": 2,
      "max": 400
    },
    "step": {
      "min": 0
    }
  },
  "trajectory_xray": {
    "align": {
      "values": [
        "none",
        "se",
        "sim"
      ]
    },
    "amount": {
      "min": 0.0,
      "max": 2.0
    },
    "mode": {
      "values": [
        "zigzag",
        "drift",
        "mixed"
      ]
    },
    "path": {
      "values": [
        "loop",
        "straight"
      ]
    },
    "rpe_delta": {
      "min": 1,
      "max": 10
    }
  },
  "honest_meter": {
    "mystery_round": {
      "min": 0
    },
    "n_a": {
      "min": 0,
      "max": 1000
    },
    "n_b": {
      "min": 0,
      "max": 1000
    },
    "p_a": {
      "min": 0.0,
      "max": 1.0
    },
    "p_b": {
      "min": 0.0,
      "max": 1.0
    },
    "paper_round": {
      "min": 0
    }
  },
  "lab": {
    "q_f": {
      "min": 0.0001,
      "max": 100.0
    },
    "q_true": {
      "min": 0.0001,
      "max": 100.0
    },
    "r_f": {
      "min": 0.01,
      "max": 100.0
    },
    "r_true": {
      "min": 0.01,
      "max": 100.0
    }
  }
};
