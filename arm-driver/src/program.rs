//! corvid's URScript program: what arm-driver uploads on the script port (30003), and the
//! register map it speaks over RTDE. Registers 24..47 only: 0..23 belong to fieldbus adapters.
//!
//! ```text
//! inputs (driver → program)                     outputs (program → driver)
//! int 24  mode: 0 hold, 1 servo                 int 24  status: 1 ready, 2 servoing,
//! int 25  watchdog counter (every cycle)                3 stopped: targets went stale, 4 fault
//! int 26  gripper: 0 open, 1 closed             int 25  last target sequence seen
//! int 27  target sequence (+1 per new target)
//! dbl 24..29  joint target (rad)
//! dbl 30  servoj t (s)       dbl 31 lookahead (s)    dbl 32 gain
//! dbl 33  stop deceleration (rad/s²)    dbl 34 stale limit (cycles without a new target)
//! ```
//!
//! Safety on the controller side, not only in the driver: the RTDE watchdog on int 25 is armed
//! before any motion (a driver that dies stops the program within one watchdog period), and a
//! target sequence that stops advancing for `stale limit` cycles brings the arm to a stop with
//! the configured deceleration — servoj alone would keep tracking the last target.

/// Input integer registers.
pub mod reg_in {
    /// 0 hold, 1 servo.
    pub const MODE: usize = 24;
    /// Incremented by the driver every cycle; the RTDE watchdog watches it.
    pub const WATCHDOG: usize = 25;
    /// 0 open, 1 closed.
    pub const GRIPPER: usize = 26;
    /// +1 for every new joint target.
    pub const TARGET_SEQ: usize = 27;
    /// First of the six joint target doubles.
    pub const Q: usize = 24;
    /// servoj `t`.
    pub const SERVO_T: usize = 30;
    /// servoj `lookahead_time`.
    pub const LOOKAHEAD: usize = 31;
    /// servoj `gain`.
    pub const GAIN: usize = 32;
    /// Deceleration of the stale-target stop (rad/s²).
    pub const STOP_DECEL: usize = 33;
    /// Cycles without a new target before the stop.
    pub const STALE_CYCLES: usize = 34;
}

/// Output integer registers.
pub mod reg_out {
    /// Program status.
    pub const STATUS: usize = 24;
    /// The last target sequence number the program saw.
    pub const SEQ_SEEN: usize = 25;
}

/// Values of [`reg_out::STATUS`].
pub mod status {
    /// Running, holding.
    pub const READY: i32 = 1;
    /// Tracking targets.
    pub const SERVOING: i32 = 2;
    /// Targets went stale: stopped with the configured deceleration.
    pub const STOPPED: i32 = 3;
    /// A fault (for example an invalid target).
    pub const FAULT: i32 = 4;
}

/// The first line of the program; the simulated controller recognises corvid's program by it.
pub const MARKER: &str = "# corvid-servo-program v1";

/// The program for a watchdog of `watchdog_hz` (the driver's minimum command rate).
pub fn script(watchdog_hz: f64) -> String {
    format!(
        r#"{MARKER}
def corvid_servo():
  # The watchdog first: without a driver refreshing int 25, the program stops.
  rtde_set_watchdog("input_int_register_25", {watchdog_hz:.3}, "STOP")
  write_output_integer_register(24, 1)
  global last_seq = read_input_integer_register(27)
  global stale = 0
  thread gripper_thread():
    while True:
      set_tool_digital_out(0, read_input_integer_register(26) == 1)
      sync()
    end
  end
  g = run gripper_thread()
  while True:
    seq = read_input_integer_register(27)
    if seq != last_seq:
      last_seq = seq
      stale = 0
    else:
      stale = stale + 1
    end
    write_output_integer_register(25, seq)
    if read_input_integer_register(24) == 1 and stale <= read_input_float_register(34):
      q = [read_input_float_register(24), read_input_float_register(25), read_input_float_register(26),
           read_input_float_register(27), read_input_float_register(28), read_input_float_register(29)]
      servoj(q, t=read_input_float_register(30), lookahead_time=read_input_float_register(31), gain=read_input_float_register(32))
      write_output_integer_register(24, 2)
    elif read_input_integer_register(24) == 1:
      stopj(read_input_float_register(33))
      write_output_integer_register(24, 3)
    else:
      stopj(read_input_float_register(33))
      write_output_integer_register(24, 1)
      sync()
    end
  end
end
corvid_servo()
"#
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_program_names_its_registers_and_arms_the_watchdog_first() {
        let s = script(50.0);
        assert!(s.starts_with(MARKER));
        let wd = s.find("rtde_set_watchdog").unwrap();
        assert!(wd < s.find("servoj").unwrap(), "watchdog before any motion");
        assert!(s.contains("\"input_int_register_25\", 50.000"));
        // Only the external clients' range.
        for n in 0..24 {
            assert!(!s.contains(&format!("register({n})")), "register {n}");
        }
    }
}
