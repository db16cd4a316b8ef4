# The bundled quad with viscous dampers between the support and each of its four bodies (every DOF),
# so its resonances and anti-resonances have Q of a few to a few tens: synthetic "measurements" for
# the fit tests (tests/test_fit.py) and benchmarks/bench_fit.py, whose 500 log-spaced points resolve them.
# (The undamped quad's Q are 1e4 to 1e8: a local fit of its transfer functions is hopeless unless it
# starts within a fraction of a line width.)
extends: quad
name: quad_damped
dampers:
  - name: top
    from: {body: "00", at: [0, 0, -0.4162]}
    to: {body: 0}
    damping: [100, 100, 100, 2, 0.5, 2]   # N s/m and N m s/rad
  - name: uim
    from: {body: "00", at: [0, 0, -0.6931]}
    to: {body: 1}
    damping: [30, 30, 30, 1, 0.3, 1]
  - name: pum
    from: {body: "00", at: [0, 0, -1.0342]}
    to: {body: 2}
    damping: [30, 30, 30, 1, 0.5, 1]
  - name: test
    from: {body: "00", at: [0, 0, -1.6362]}
    to: {body: 3}
    damping: [30, 30, 30, 1, 0.5, 1]
