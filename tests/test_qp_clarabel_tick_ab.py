"""diagrams/studies/clarabel_tick_ab.py: the two variants' programs take the ticks in turns, and
an A/A run (today's against today's) solves every QP to the same bits, and a variant that
differs in the last bits is told apart; no timing assertions."""

from script_modules import load_script

from drake_biped.control.qp import ParametricQp


def _study():
    return load_script("diagrams/studies/clarabel_tick_ab.py")


def test_the_variants_take_the_ticks_in_turns_and_an_a_a_run_gives_the_same_bits():
    study = _study()
    solves = [0, 0]

    def counting(index):
        class Counting(ParametricQp):
            def solve(self, initial_guess=None):
                solves[index] += 1
                return super().solve(initial_guess)

        return Counting

    variants = study.Variants((counting(0), counting(1)))
    row = study.run(variants, "stand", 0.05, first=1)
    assert set(row) == {"old", "new"} and row["old"]["solve"]["median"] > 0
    assert min(solves) > 10 and abs(solves[0] - solves[1]) <= 1  # every other tick each
    assert variants.checked == 0
    variants.check = True
    study.run(variants, "stand", 0.05, first=0)
    assert variants.checked > 10 and variants.same == variants.checked


def test_the_check_tells_a_variant_that_differs_in_the_last_bits():
    study = _study()

    class Nudged(ParametricQp):  # the same solve, x moved by one part in 1e15
        def solve(self, initial_guess=None):
            result = super().solve(initial_guess)
            result.x = result.x * (1.0 + 1e-15) + 1e-300
            return result

    variants = study.Variants((ParametricQp, Nudged))
    variants.check = True
    study.run(variants, "stand", 0.05, first=0)
    assert variants.checked > 10 and variants.same < variants.checked
