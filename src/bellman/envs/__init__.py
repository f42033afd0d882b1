"""Environments: the gridworld of Q3/Q6, the chain of Q7, the random walks, CartPole helpers."""
