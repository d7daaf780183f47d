"""The fatal state's answer, as both misuse suites check it (FMI 2.0 2.1.3 fmi2Fatal, FMI 3.0
2.2.3 fmi3Fatal): a call on a fatal instance returns Fatal and logs exactly one message, of
status Fatal, that starts "<function>: the instance is in the fatal state"."""


def answered_fatal(fn, r, new, fatal):
    """Whether the call of `fn` that returned `r` and logged the messages `new` (the host's
    (status, category, text) tuples) gave the fatal state's answer; `fatal` is the version's
    Fatal status."""
    return (r == fatal and len(new) == 1 and new[0][0] == fatal
            and new[0][2].startswith(f"{fn}: the instance is in the fatal state"))
