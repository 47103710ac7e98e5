# Every value from the authors' code (SPEC §7).
name: authors_code
target_policy_noise: 0.2
