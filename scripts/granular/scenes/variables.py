"""Output variables of a scene: a block-averaged scalar with its standard error."""
from ..estimators.blocks import block_mean


def add_scalar(variables, name, per_block, units, long_name):
    """Put the block mean of ``per_block`` and its standard error into ``variables`` as Q and Q_err."""
    mean, err = block_mean(per_block)
    variables[name] = ((), float(mean), dict(units=units, long_name=long_name))
    variables[name + "_err"] = ((), float(err), dict(units=units, long_name="standard error of " + long_name))
    return mean, err
