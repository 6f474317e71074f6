# GA parameters of paper §5.2; Newton of eq (12); feature selection of eq (13).
algorithm: improved             # sga | esga | improved | gradient | cma | module:attribute (a plugin)
scheme: 1                       # eq (13): 1 (0.5, 1), 2 (0.45, 0.9), 3 (0, 0)
population_size: 30
generations: 100
crossover_probability: 0.6
mutation_probability_start: 0.2  # p = 0.2 + (0.001 - 0.2) gen / gen_max
mutation_probability_end: 0.001
mutation_form: printed          # printed eq (11) | michalewicz
tournament_max_copies: 2
elite_retention: 0.5
newton_iterations: 3
newton_mode: printed            # printed: x - f/f' (eq 12) | minimize: x - f'/f''
newton_step_s: 1.0e-6
interval_bounds_s: [0.05, 1.0]
gradient:
  starts: 1                     # one start run to convergence reaches the best known f
  max_iterations: 1000
  tolerance: 1.0e-10
cma:                            # CMA-ES (pycma), beyond the paper
  sigma0: 0.3                   # initial step in z, x = lo + (hi - lo)(1 + sin z)/2
  population_size: 30
evaluation_budget: 75000        # per trial, for CMA-ES and plugged-in optimizers
settings: {}                    # handed to a plugged-in optimizer as its settings mapping
