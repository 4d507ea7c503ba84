//! Enumerations and bitfields shared by several messages (IMC global names).

imc_enum! {
    /// Units of a `z` reference (IMC `ZUnits`).
    ZUnits: u8 {
        NONE = 0,
        DEPTH = 1,
        ALTITUDE = 2,
        HEIGHT = 3,
    }
}

imc_enum! {
    /// Units of a speed reference (IMC `SpeedUnits`).
    SpeedUnits: u8 {
        METERS_PS = 0,
        RPM = 1,
        PERCENTAGE = 2,
    }
}

imc_enum! {
    /// Kind of system (IMC `SystemType`).
    SystemType: u8 {
        CCU = 0,
        HUMANSENSOR = 1,
        UUV = 2,
        USV = 3,
        UAV = 4,
        UGV = 5,
        STATICSENSOR = 6,
        MOBILESENSOR = 7,
        WSN = 8,
    }
}

imc_bitfield! {
    /// Active control loops (IMC `CLoopsMask`).
    CLoopsMask: u32 {
        NONE = 0x0000_0000,
        PATH = 0x0000_0001,
        TELEOPERATION = 0x0000_0002,
        ALTITUDE = 0x0000_0004,
        DEPTH = 0x0000_0008,
        ROLL = 0x0000_0010,
        PITCH = 0x0000_0020,
        YAW = 0x0000_0040,
        SPEED = 0x0000_0080,
        YAW_RATE = 0x0000_0100,
        VERTICAL_RATE = 0x0000_0200,
        TORQUE = 0x0000_0400,
        FORCE = 0x0000_0800,
        VELOCITY = 0x0000_1000,
        THROTTLE = 0x0000_2000,
        EXTERNAL = 0x4000_0000,
        NO_OVERRIDE = 0x8000_0000,
        ALL = 0xFFFF_FFFF,
    }
}
