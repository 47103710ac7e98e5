# The paper's LQG K(z) (env=wagner).
name: lqg
label: lqg
