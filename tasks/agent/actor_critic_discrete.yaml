# Agent option "actor_critic_discrete": lfo.agents.make("actor_critic_discrete", **params). Its arguments, their types and
# defaults are those of its class (lfo.agents.params_schema("actor_critic_discrete")); these are the values it uses.
defaults:
  - actor_critic_discrete_schema
  - _self_

params:
  hidden: 64            # MLP width
  lr: 0.001             # Adam learning rate
  gamma: 1.0            # 1: the return is the progress still to gain (lfo/agents/reinforce.py)
  lam: 0.9              # GAE lambda (lfo/agents/actor_critic.py)
  batch: 64             # lock-step episodes per update (the vector env's size)
  max_moves: 10         # moves per episode
  entropy: 0.003        # entropy bonus
  warm_start: true      # clone the captured takes' moves first (lfo/agents/warm_start.py)
  clone_steps: 400      # Adam steps of that cloning
  curriculum: 0.3       # share of the budget over which layouts widen from the table's middle to its edges
  mask_off_table: true  # never pick a cell whose slide would leave the table (lfo/envs/static_frame.py)
  train_seconds: 60.0   # the budget when no other is given (lfo.train uses agents.train_seconds)
