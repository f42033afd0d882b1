"""Model-free learning: tabular Q-learning (:mod:`.q_learning`) and step-size schedules."""
