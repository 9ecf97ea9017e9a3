"""The figures: paper style, the paper's figures, the reproduction study's figures, the animation."""
