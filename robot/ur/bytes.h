#pragma once

// Big-endian reading and writing of the UR controller's binary protocols (RTDE, primary).
// A reader never reads past its end: a short packet is a ProtocolError naming what was missing,
// never undefined behaviour, so a malformed packet from the network cannot crash a client.

#include <bit>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

namespace evlm::ur {

/// A packet that does not follow the protocol: the message names the packet and the field.
class ProtocolError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class ByteWriter {
public:
    void u8(std::uint8_t v) { m_out.push_back(static_cast<char>(v)); }
    void i8(std::int8_t v) { u8(static_cast<std::uint8_t>(v)); }
    void u16(std::uint16_t v) { big(v); }
    void u32(std::uint32_t v) { big(v); }
    void i32(std::int32_t v) { big(static_cast<std::uint32_t>(v)); }
    void u64(std::uint64_t v) { big(v); }
    void f64(double v) { big(std::bit_cast<std::uint64_t>(v)); }
    void bytes(std::string_view s) { m_out.append(s); }
    /// A uint8 length followed by the text (at most 255 bytes; longer text is cut).
    void shortString(std::string_view s) {
        const std::string_view cut = s.substr(0, 255);
        u8(static_cast<std::uint8_t>(cut.size()));
        bytes(cut);
    }
    std::string& data() { return m_out; }
    std::string take() { return std::move(m_out); }

private:
    template <typename T>
    void big(T v) {
        for (int shift = 8 * (static_cast<int>(sizeof(T)) - 1); shift >= 0; shift -= 8)
            m_out.push_back(static_cast<char>((v >> shift) & 0xff));
    }
    std::string m_out;
};

class ByteReader {
public:
    /// `what` names the packet in errors: "RTDE data package".
    ByteReader(std::string_view data, std::string_view what)
        : m_data(data)
        , m_what(what) {}

    std::uint8_t u8(std::string_view field) { return static_cast<std::uint8_t>(take(1, field)[0]); }
    std::int8_t i8(std::string_view field) { return static_cast<std::int8_t>(u8(field)); }
    std::uint16_t u16(std::string_view field) { return big<std::uint16_t>(field); }
    std::uint32_t u32(std::string_view field) { return big<std::uint32_t>(field); }
    std::int32_t i32(std::string_view field) { return static_cast<std::int32_t>(u32(field)); }
    std::uint64_t u64(std::string_view field) { return big<std::uint64_t>(field); }
    double f64(std::string_view field) { return std::bit_cast<double>(u64(field)); }
    std::string_view bytes(std::size_t n, std::string_view field) { return take(n, field); }
    std::string_view shortString(std::string_view field) { return take(u8(field), field); }
    std::string_view rest() {
        const std::string_view r = m_data.substr(m_pos);
        m_pos = m_data.size();
        return r;
    }
    std::size_t remaining() const { return m_data.size() - m_pos; }
    bool atEnd() const { return m_pos == m_data.size(); }
    /// Throws unless every byte was read: a packet longer than its fields is malformed too.
    void expectEnd() const {
        if (!atEnd())
            throw ProtocolError(std::string(m_what) + ": " + std::to_string(remaining()) +
                                " bytes left over after the last field");
    }

private:
    std::string_view take(std::size_t n, std::string_view field) {
        if (n > remaining())
            throw ProtocolError(std::string(m_what) + ": ends before its field '" +
                                std::string(field) + "' (" + std::to_string(n) + " bytes needed, " +
                                std::to_string(remaining()) + " left)");
        const std::string_view r = m_data.substr(m_pos, n);
        m_pos += n;
        return r;
    }
    template <typename T>
    T big(std::string_view field) {
        const std::string_view b = take(sizeof(T), field);
        T v = 0;
        for (const char c : b)
            v = static_cast<T>((v << 8) | static_cast<unsigned char>(c));
        return v;
    }
    std::string_view m_data;
    std::string_view m_what;
    std::size_t m_pos = 0;
};

} // namespace evlm::ur
