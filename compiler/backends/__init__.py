"""gtc's build artifacts: the writers that put what gtdomain produces from the IR (prompt templates, decoding
grammar, reward spec) into a build directory."""
