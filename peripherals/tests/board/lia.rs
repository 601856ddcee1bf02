//! The LIA as the host end of comm port 1: flow control, order, word rate, stalls.

use std::collections::VecDeque;

use c40_peripherals::lia::{Lia, LiaConfig, LiaPort};

/// A C40 output FIFO (8 words) written by the CPU/DMA at one word per cycle, drained into
/// the LIA; the host reads one word every `host_period` cycles.
fn run(host_period: u64, n: u32, cfg: LiaConfig, event_driven: bool) -> (Vec<u32>, u64, LiaPort) {
    let mut lia = LiaPort::new(cfg);
    let mut fifo: VecDeque<u32> = VecDeque::new();
    let mut next = 0u32;
    let mut writer_stalls = 0u64;
    let mut got = Vec::new();
    let mut retry_at = 0u64;
    let mut now = 0u64;
    while got.len() < n as usize {
        // Link: the port offers its oldest word.
        if let Some(&w) = fifo.front() {
            if !event_driven || now >= retry_at {
                if lia.try_receive(w, now) {
                    fifo.pop_front();
                } else {
                    // An event-driven port retries when the LIA says, or after a host read.
                    retry_at = lia.next_receive_cycle().unwrap_or(u64::MAX);
                }
            }
        }
        // Writer at full rate.
        if next < n {
            if fifo.len() < 8 {
                fifo.push_back(next);
                next += 1;
            } else {
                writer_stalls += 1;
            }
        }
        // Slow host.
        if now.is_multiple_of(host_period) {
            if let Some(w) = lia.pop() {
                got.push(w);
                retry_at = retry_at.min(now + 1);
            }
        }
        now += 1;
        assert!(now < 100_000_000, "no progress");
    }
    (got, writer_stalls, lia)
}

#[test]
fn slow_host_stalls_the_writer_nothing_lost_in_order() {
    let n = 3000;
    for event_driven in [false, true] {
        let cfg = LiaConfig {
            host_queue_words: Some(8),
            ..LiaConfig::default()
        };
        let (got, writer_stalls, lia) = run(1000, n, cfg, event_driven);
        assert_eq!(got, (0..n).collect::<Vec<_>>(), "complete and in order");
        let c = lia.counters();
        assert_eq!(c.words_to_host, u64::from(n));
        assert_eq!(c.host_reads, u64::from(n));
        // The host reads a word per 1000 cycles: the writer spends nearly all of it stalled,
        // and the link sees the full host queue as the cause.
        assert!(writer_stalls > u64::from(n - 20) * 990, "{writer_stalls}");
        assert!(c.host_full_stall_cycles > u64::from(n - 20) * 900, "{c:?}");
        assert!(c.refusals > 0);
    }
}

#[test]
fn word_rate_limits_a_fast_host() {
    // Host reads every cycle; the LIA takes one word per cycles_per_word.
    let cfg = LiaConfig {
        words_per_second: 1.0e6,
        ..LiaConfig::default()
    };
    assert_eq!(cfg.cycles_per_word(), 25);
    let (got, _, lia) = run(1, 400, cfg, false);
    assert_eq!(got, (0..400).collect::<Vec<_>>());
    let c = lia.counters();
    assert_eq!(c.host_full_stall_cycles, 0);
    assert!(c.rate_stall_cycles >= 399 * 24, "{c:?}");
}

#[test]
fn host_to_dsp_at_the_word_rate() {
    let lia = Lia::seed(LiaConfig::default());
    assert!(lia.host(0).is_none());
    let h = lia.host(1).unwrap();
    assert_eq!(h.config().cycles_per_word(), 100);
    h.write(&[10, 11, 12]);
    assert_eq!(h.pending_to_dsp(), 3);
    let mut got = Vec::new();
    h.with(|p| {
        for now in 0..1000 {
            if let Some(w) = p.try_send(now) {
                got.push((now, w));
            }
        }
        assert_eq!(p.next_send_cycle(), None);
    });
    assert_eq!(got, vec![(0, 10), (100, 11), (200, 12)]);
    assert_eq!(h.counters().words_to_dsp, 3);
}

#[test]
fn stopped_host_blocks_then_resumes() {
    let mut p = LiaPort::new(LiaConfig {
        words_per_second: 25.0e6,
        host_queue_words: Some(4),
        ..LiaConfig::default()
    });
    for (i, now) in (0..4).zip(0..) {
        assert!(p.try_receive(i, now));
    }
    assert!(!p.try_receive(4, 10));
    assert_eq!(
        p.next_receive_cycle(),
        None,
        "full: only a host read frees it"
    );
    assert!(!p.try_receive(4, 500));
    assert_eq!(p.pop_n(2), vec![0, 1]);
    assert!(p.try_receive(4, 1000));
    assert_eq!(p.counters().host_full_stall_cycles, 990);
    assert_eq!(p.available(), 3);
    // A stopped host takes nothing, however empty its queue; restarting wakes the link.
    p.set_stopped(true);
    assert!(!p.try_receive(5, 2000));
    assert_eq!(p.next_receive_cycle(), None);
    p.set_stopped(false);
    assert_eq!(p.next_event(), Some(2000));
    assert!(p.try_receive(5, 2001));
    assert_eq!(p.counters().host_full_stall_cycles, 991);
    assert_eq!(p.pop_n(10), vec![2, 3, 4, 5]);
}

/// The chip's side reads the port's next wake-up from a mirror, without the lock: after
/// any mix of chip-side and host-side calls it equals the port's own answer, and a clone
/// of the port (a report's copy) never moves it.
#[test]
fn the_links_lock_free_wake_up_is_the_ports() {
    use c40_emulator::chip::CommLink;
    let (mut link, host) = LiaPort::shared(LiaConfig {
        words_per_second: 2.0e6,
        host_queue_words: Some(3),
        ..LiaConfig::default()
    });
    let mut x = 0x9E37_79B9_7F4A_7C15u64;
    let mut now = 0u64;
    let mut woken = 0;
    for i in 0..5_000u32 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        now += x >> 60;
        match x % 9 {
            0 | 1 => {
                if link.can_accept(now) {
                    link.deliver(now, i);
                }
            }
            2 => {
                if link.peek_send(now).is_some() {
                    link.sent(now);
                }
            }
            3 => link.advance(now),
            4 => drop(host.pop()),
            5 => host.write(&[i, i + 1]),
            6 => host.set_stopped(x >> 20 & 1 == 0),
            7 => {
                let mut copy = host.with(|p| p.clone());
                copy.set_stopped(false);
                copy.advance(now + 1_000_000);
            }
            _ => drop(host.pop_n(2)),
        }
        let want = host.with(|p| p.next_event());
        woken += want.is_some() as u32;
        assert_eq!(link.next_event(), want, "step {i}");
    }
    assert!(woken > 100, "the walk must reach scheduled wake-ups ({woken})");
}
