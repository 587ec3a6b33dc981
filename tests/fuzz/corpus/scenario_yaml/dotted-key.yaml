arm.mode: velocity
scenario: {duration_s: 1.5, seed: 3}
