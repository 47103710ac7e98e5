# Follow the paper text except where its numbers show the code's values (SPEC §7).
name: paper
target_policy_noise: 0.1
