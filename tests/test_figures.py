"""Plotted series of long records are decimated (figures.decimate): fewer points, the same
line at a figure's resolution (every extremum, every gap)."""

import numpy as np

from drake_biped.analysis.figures import decimate, decimate_band


def test_a_short_series_is_drawn_as_it_is():
    t = np.linspace(0, 1, 600)
    y = np.sin(t)
    td, yd = decimate(t, y, buckets=200)
    assert td is t and yd is y


def test_a_long_series_keeps_its_extrema_in_time_order():
    rng = np.random.default_rng(0)
    t = np.arange(300_001) * 1e-3
    y = np.sin(2 * np.pi * t / 3.0) + 0.01 * rng.standard_normal(len(t))
    y[123_456] = 5.0  # a one-sample spike
    y[200_000] = -4.0
    td, yd = decimate(t, y, buckets=2000)
    assert len(td) <= 3 * 2000 < len(t) / 40
    assert np.all(np.diff(td) >= 0)  # in time order (a run's min and max may coincide)
    assert yd.max() == 5.0 and yd.min() == -4.0 and 123.456 in td
    # each run's range is the series' range over the run: the drawn envelope is the same
    k = -(-len(t) // 2000)
    last = (-(-len(t) // k) - 1) * k  # the last run's start (a shorter run)
    for start in (0, 50 * k, last):
        run = slice(start, start + k)
        inside = (td >= t[run][0]) & (td <= t[run][-1])
        assert yd[inside].max() == y[run].max() and yd[inside].min() == y[run].min()
    # every drawn point is a sample of the series
    np.testing.assert_array_equal(np.interp(td, t, y), yd)


def test_gaps_stay_gaps():
    t = np.arange(100_000.0)
    y = np.cos(t / 1000.0)
    y[40_000:60_000] = np.nan  # a swing output outside single support
    y[80_000] = np.nan  # a one-sample gap
    td, yd = decimate(t, y, buckets=500)
    gaps = np.isnan(yd)
    assert gaps.any() and not np.isnan(yd[td < 40_000]).any()
    assert np.isnan(yd[(td >= 40_200) & (td < 59_800)]).all()  # inside the gap: no line
    assert np.isnan(yd[td == 80_000]).all() and (td == 80_000).any()


def test_a_band_keeps_its_widest_extent():
    t = np.arange(50_000.0)
    lo = np.where((t // 1000) % 2 == 0, -1.0, 0.5)
    hi = lo + 0.2
    lo[10_000:12_000], hi[10_000:12_000] = np.nan, np.nan
    tb, lob, hib = decimate_band(t, lo, hi, buckets=100)
    assert len(tb) == 200 and np.all(np.diff(tb) >= 0)
    assert np.nanmin(lob) == -1.0 and np.nanmax(hib) == 0.7
    assert np.isnan(lob[(tb > 10_000) & (tb < 11_999)]).all()


def test_a_band_run_holds_from_its_first_to_its_last_sample_and_a_nan_blanks_no_run():
    t = np.arange(10_050.0)  # 101 runs of 100 samples, the last of 50
    lo, hi = np.sin(t / 300.0), np.sin(t / 300.0) + 1.0
    lo[1_050:1_130], hi[1_050:1_130] = np.nan, np.nan  # the end of run 10, the start of 11
    tb, lob, hib = decimate_band(t, lo, hi, buckets=101)
    k = 100
    np.testing.assert_array_equal(tb[0::2], t[0::k])  # each run from its first sample ...
    np.testing.assert_array_equal(tb[1::2], np.r_[t[k - 1 :: k], t[-1]])  # ... to its last
    # a run partly without contact still shows the band of the samples that have it
    for run in (10, 11):
        samples = slice(run * k, (run + 1) * k)
        assert lob[2 * run] == np.nanmin(lo[samples]) and hib[2 * run] == np.nanmax(hi[samples])
