"""Independent oracles the tests compare railsim with: written out by hand or re-typed from their
sources, never computed by the code under test.

- `hand_models`: the restrained wheelset's Routh-Hurwitz boundary and the rigid bogie, by hand.
- `table1`: the paper's Table 1 as docs/model.md reads it, re-typed, and the parameter file read
  without the solver.
- `headline`: the headline numbers several tests assert (critical speeds, conicity), each with its
  source.
"""
