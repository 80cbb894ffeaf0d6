//! GNSS time systems and the IMU's time base (docs/filter.md §8.23): calendar dates, GPS weeks,
//! UTC with its leap seconds, all in exact integer nanoseconds.
//!
//! A GNSS file's time tags are GPST (as a calendar date or as week and seconds of week), UTC or
//! JST (UTC + 9 h, RTKLIB's third choice). The IMU log's time stamps are in one of the
//! [`TimeBase`]s; every fix is converted to that base before the filter sees it. Nothing here
//! goes through floating point: a calendar time with up to nine decimals maps to the same
//! nanosecond on every machine.

/// The GPS epoch, 1980-01-06 00:00:00, as POSIX seconds (UTC; GPS − UTC was 0 then).
pub const GPS_EPOCH_UNIX_S: i64 = 315_964_800;
/// Seconds in a GPS week.
pub const WEEK_S: i64 = 604_800;
const NS: i64 = 1_000_000_000;

/// The UTC dates (year, month; the first of the month at 00:00:00 UTC) from which GPS − UTC
/// took the value in the second field \[s\]: every leap second since the GPS epoch. There has been
/// none since 2017-01-01 (IERS Bulletin C announces each six months ahead); a later one is a
/// change of this table, which the tests pin.
pub const LEAP_SECONDS: [(i64, i64, i64); 18] = [
    (1981, 7, 1),
    (1982, 7, 2),
    (1983, 7, 3),
    (1985, 7, 4),
    (1988, 1, 5),
    (1990, 1, 6),
    (1991, 1, 7),
    (1992, 7, 8),
    (1993, 7, 9),
    (1994, 7, 10),
    (1996, 1, 11),
    (1997, 7, 12),
    (1999, 1, 13),
    (2006, 1, 14),
    (2009, 1, 15),
    (2012, 7, 16),
    (2015, 7, 17),
    (2017, 1, 18),
];

/// The time system of a GNSS file's time tags.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimeSystem {
    /// GPS time (no leap seconds).
    Gpst,
    /// Coordinated universal time: GPST − the leap seconds of [`LEAP_SECONDS`].
    Utc,
    /// Japan standard time, UTC + 9 h.
    Jst,
}

/// What the IMU log's time stamps count, and so the time base every GNSS time is converted to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TimeBase {
    /// Seconds since the start of the GPS week of the file's first epoch (the seconds of the
    /// week, continued past 604 800 s across a week rollover rather than wrapped).
    #[default]
    GpsWeek,
    /// Seconds since the GPS epoch, 1980-01-06 00:00:00 GPST.
    Gps,
    /// POSIX seconds of UTC (leap seconds not counted, as `time_t`).
    Unix,
}

/// Days from 1970-01-01 to a date of the proleptic Gregorian calendar.
pub const fn days_from_civil(year: i64, month: i64, day: i64) -> i64 {
    let (y, m) = if month <= 2 {
        (year - 1, month + 9)
    } else {
        (year, month - 3)
    };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let doy = (153 * m + 2) / 5 + day - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

fn days_in_month(year: i64, month: i64) -> i64 {
    match month {
        1 | 3 | 5 | 7 | 8 | 10 | 12 => 31,
        4 | 6 | 9 | 11 => 30,
        _ if (year % 4 == 0 && year % 100 != 0) || year % 400 == 0 => 29,
        _ => 28,
    }
}

/// A calendar date `yyyy/mm/dd` (or `yyyy-mm-dd`) and time `hh:mm:ss[.fffffffff]` as
/// nanoseconds since 1970-01-01 00:00:00 of the same time scale (no leap second inside: a
/// second 60 is refused). `None` for anything else, a day the month does not have included.
pub fn parse_calendar_ns(date: &str, time: &str) -> Option<i64> {
    let mut d = date.split(['/', '-']);
    let year: i64 = digits(d.next()?, 4)?;
    let month: i64 = digits(d.next()?, 2)?;
    let day: i64 = digits(d.next()?, 2)?;
    if d.next().is_some() || !(1..=12).contains(&month) || !(1900..=2199).contains(&year) {
        return None;
    }
    if day < 1 || day > days_in_month(year, month) {
        return None;
    }
    let mut t = time.split(':');
    let hour: i64 = digits(t.next()?, 2)?;
    let minute: i64 = digits(t.next()?, 2)?;
    let seconds = t.next()?;
    if t.next().is_some() || hour > 23 || minute > 59 {
        return None;
    }
    let (whole, fraction) = seconds.split_once('.').unwrap_or((seconds, ""));
    let whole: i64 = digits(whole, 2)?;
    if whole > 59 || fraction.len() > 9 || !fraction.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let mut frac_ns = 0_i64;
    for k in 0..9 {
        frac_ns = frac_ns * 10
            + fraction
                .as_bytes()
                .get(k)
                .map_or(0, |b| i64::from(b - b'0'));
    }
    let s = days_from_civil(year, month, day) * 86_400 + hour * 3600 + minute * 60 + whole;
    Some(s * NS + frac_ns)
}

/// An unsigned decimal integer of 1 to `max_len` digits.
fn digits(text: &str, max_len: usize) -> Option<i64> {
    if text.is_empty() || text.len() > max_len || !text.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    text.parse().ok()
}

/// GPS − UTC \[s\] at a UTC instant given as POSIX nanoseconds.
pub fn gps_minus_utc_s(unix_utc_ns: i64) -> i64 {
    LEAP_SECONDS
        .iter()
        .rev()
        .find(|&&(y, m, _)| unix_utc_ns >= days_from_civil(y, m, 1) * 86_400 * NS)
        .map_or(0, |&(_, _, leap)| leap)
}

/// GPS nanoseconds (since the GPS epoch) of a time of `system` given as calendar nanoseconds
/// since 1970-01-01 ([`parse_calendar_ns`]).
pub fn calendar_to_gps_ns(calendar_ns: i64, system: TimeSystem) -> i64 {
    let epoch_ns = GPS_EPOCH_UNIX_S * NS;
    match system {
        TimeSystem::Gpst => calendar_ns - epoch_ns,
        TimeSystem::Utc => calendar_ns - epoch_ns + gps_minus_utc_s(calendar_ns) * NS,
        TimeSystem::Jst => {
            let utc = calendar_ns - 9 * 3600 * NS;
            utc - epoch_ns + gps_minus_utc_s(utc) * NS
        }
    }
}

/// GPS nanoseconds of a GPS week and seconds of week (already in nanoseconds).
pub fn week_to_gps_ns(week: i64, seconds_of_week_ns: i64) -> i64 {
    week * WEEK_S * NS + seconds_of_week_ns
}

/// The POSIX UTC nanoseconds of a GPS time.
pub fn gps_to_unix_ns(gps_ns: i64) -> i64 {
    // The leap second in force is the last whose start, in GPS time, is not after `gps_ns`.
    let epoch_ns = GPS_EPOCH_UNIX_S * NS;
    let leap = LEAP_SECONDS
        .iter()
        .rev()
        .find(|&&(y, m, leap)| {
            gps_ns >= days_from_civil(y, m, 1) * 86_400 * NS - epoch_ns + leap * NS
        })
        .map_or(0, |&(_, _, leap)| leap);
    gps_ns + epoch_ns - leap * NS
}

/// The GPS week of a GPS time.
pub fn gps_week(gps_ns: i64) -> i64 {
    gps_ns.div_euclid(WEEK_S * NS)
}

/// A GPS time in `base`; `week` is the week [`TimeBase::GpsWeek`] counts from.
pub fn to_time_base(gps_ns: i64, base: TimeBase, week: i64) -> i64 {
    match base {
        TimeBase::GpsWeek => gps_ns - week * WEEK_S * NS,
        TimeBase::Gps => gps_ns,
        TimeBase::Unix => gps_to_unix_ns(gps_ns),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calendar_dates_and_weeks_match_known_instants() {
        // GPS week 2048 began on 2019-04-07 00:00:00 GPST (the second week-number rollover).
        let t = calendar_to_gps_ns(
            parse_calendar_ns("2019/04/07", "00:00:00").unwrap(),
            TimeSystem::Gpst,
        );
        assert_eq!(t, week_to_gps_ns(2048, 0));
        assert_eq!(gps_week(t), 2048);
        assert_eq!(gps_week(t - 1), 2047);
        // The GPS epoch itself, and week 1024 (1999-08-22).
        assert_eq!(
            calendar_to_gps_ns(
                parse_calendar_ns("1980/01/06", "00:00:00").unwrap(),
                TimeSystem::Gpst
            ),
            0
        );
        assert_eq!(
            calendar_to_gps_ns(
                parse_calendar_ns("1999-08-22", "00:00:00").unwrap(),
                TimeSystem::Gpst
            ),
            week_to_gps_ns(1024, 0)
        );
        // Nine decimals are exact.
        assert_eq!(
            parse_calendar_ns("1970/01/01", "00:00:00.000000001"),
            Some(1)
        );
        assert_eq!(
            parse_calendar_ns("1970/01/01", "00:00:01.5"),
            Some(1_500_000_000)
        );
    }

    #[test]
    fn utc_differs_from_gpst_by_the_leap_seconds_of_its_date() {
        // 18 s since 2017-01-01: 2019-04-06 23:59:42 UTC is the start of week 2048.
        let utc = parse_calendar_ns("2019/04/06", "23:59:42").unwrap();
        assert_eq!(
            calendar_to_gps_ns(utc, TimeSystem::Utc),
            week_to_gps_ns(2048, 0)
        );
        // The step: the last second of 2016 had 17 s, the first of 2017 18 s.
        let before = parse_calendar_ns("2016/12/31", "23:59:59").unwrap();
        let after = parse_calendar_ns("2017/01/01", "00:00:00").unwrap();
        assert_eq!(gps_minus_utc_s(before), 17);
        assert_eq!(gps_minus_utc_s(after), 18);
        // Across the leap second, GPS time advances by 2 s while UTC's calendar advances by 1.
        assert_eq!(
            calendar_to_gps_ns(after, TimeSystem::Utc)
                - calendar_to_gps_ns(before, TimeSystem::Utc),
            2 * NS
        );
        // JST is UTC + 9 h.
        let jst = parse_calendar_ns("2019/04/07", "08:59:42").unwrap();
        assert_eq!(
            calendar_to_gps_ns(jst, TimeSystem::Jst),
            week_to_gps_ns(2048, 0)
        );
        // Before the first leap second, none.
        assert_eq!(
            gps_minus_utc_s(parse_calendar_ns("1981/06/30", "23:59:59").unwrap()),
            0
        );
    }

    #[test]
    fn gps_to_unix_inverts_utc_to_gps_on_every_side_of_every_leap_second() {
        for &(y, m, _) in &LEAP_SECONDS {
            let start = days_from_civil(y, m, 1) * 86_400 * NS;
            for offset_ns in [-3 * NS, -NS, -1, 0, 1, NS, 3 * NS, 86_400 * NS] {
                let utc = start + offset_ns;
                let gps = calendar_to_gps_ns(utc, TimeSystem::Utc);
                assert_eq!(gps_to_unix_ns(gps), utc, "{y}-{m} {offset_ns}");
            }
        }
    }

    #[test]
    fn malformed_dates_and_times_are_refused() {
        for (d, t) in [
            ("2019/02/29", "00:00:00"),
            ("2019/13/01", "00:00:00"),
            ("2019/04/00", "00:00:00"),
            ("2019/04/07", "24:00:00"),
            ("2019/04/07", "00:60:00"),
            ("2019/04/07", "00:00:60"),
            ("2019/04/07", "00:00:00.0000000001"),
            ("2019/04/07", "00:00:0x"),
            ("2019/04/07", "00:00"),
            ("19/04/07", "00:00:00.5"),
            ("2019/04/07/1", "00:00:00"),
            ("2019/04/07", "-1:00:00"),
        ] {
            assert_eq!(parse_calendar_ns(d, t), None, "{d} {t}");
        }
        assert!(parse_calendar_ns("2020/02/29", "12:00:00").is_some());
    }

    #[test]
    fn the_time_bases() {
        let gps = week_to_gps_ns(2381, 491_439_749_000_000);
        assert_eq!(
            to_time_base(gps, TimeBase::GpsWeek, 2381),
            491_439_749_000_000
        );
        // Past the week's end the seconds continue.
        assert_eq!(
            to_time_base(week_to_gps_ns(2382, 1), TimeBase::GpsWeek, 2381),
            WEEK_S * NS + 1
        );
        assert_eq!(to_time_base(gps, TimeBase::Gps, 0), gps);
        assert_eq!(
            to_time_base(gps, TimeBase::Unix, 0),
            gps + GPS_EPOCH_UNIX_S * NS - 18 * NS
        );
    }
}
