// Output files: written whole as an unnamed file, then named and renamed, never through a link or a
// device, temporaries removed on failure; input files that are not regular files refused.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "deltacast/check.h"
#include "deltacast/image_io.h"
#include "deltacast/input_file.h"
#include "deltacast/options.h"
#include "deltacast/output_file.h"
#include "deltacast/output_paths.h"

namespace deltacast {
namespace {

namespace fs = std::filesystem;

class OutputFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char name[] = "/tmp/deltacast_output_file.XXXXXX";
    ASSERT_NE(::mkdtemp(name), nullptr);
    dir_ = name;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string at(const std::string& name) const { return (dir_ / name).string(); }
  int entries() const {
    return static_cast<int>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }
  static std::string read(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
  }
  fs::path dir_;
};

TEST_F(OutputFileTest, CommitRenamesTheWholeFileIntoPlace) {
  {
    OutputFile out(at("a.txt"));
    out.write(std::string("hello "));
    out.write(std::string("world"));
    EXPECT_FALSE(fs::exists(at("a.txt")));  // nothing at the target until commit
    EXPECT_EQ(entries(), 0);                // and no name in the folder: the file is unnamed
    out.commit();
  }
  EXPECT_EQ(read(at("a.txt")), "hello world");
  EXPECT_EQ(entries(), 1);  // no temporary left
}

TEST_F(OutputFileTest, SeekThenWriteOverwritesInPlace) {
  {
    OutputFile out(at("b.bin"));
    out.write(std::string("xxxxEND"));
    out.seek(0);
    out.write(std::string("HEAD"));
    EXPECT_EQ(out.position(), 4u);
    out.commit();
  }
  EXPECT_EQ(read(at("b.bin")), "HEADEND");
}

TEST_F(OutputFileTest, UncommittedFileLeavesNothing) {
  {
    OutputFile out(at("c.txt"));
    out.write(std::string("half"));
  }
  EXPECT_EQ(entries(), 0);
}

TEST_F(OutputFileTest, KilledWriterLeavesNothing) {
  // A writer that dies by SIGKILL in the middle of a file (nothing of it can run) leaves no
  // temporary: the file had no name yet.
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    OutputFile out(at("k.exr"));
    out.write(std::string("half a frame"));
    ::raise(SIGKILL);
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(entries(), 0);
}

TEST_F(OutputFileTest, ReplacesARegularFileButNeverALink) {
  write_text_file(at("old.txt"), "old");
  write_text_file(at("old.txt"), "new");
  EXPECT_EQ(read(at("old.txt")), "new");

  write_text_file(at("victim.txt"), "precious");
  fs::create_symlink(at("victim.txt"), at("link.txt"));
  EXPECT_THROW(write_text_file(at("link.txt"), "evil"), UserError);
  EXPECT_TRUE(fs::is_symlink(at("link.txt")));
  EXPECT_EQ(read(at("victim.txt")), "precious");
  EXPECT_EQ(entries(), 3);  // old.txt, victim.txt, link.txt: no temporary left
}

TEST_F(OutputFileTest, TwoWritersOfOneTargetStayApart) {
  // Two files for one target at once stay apart, and the second commit replaces the first.
  OutputFile a(at("same.txt"));
  OutputFile b(at("same.txt"));
  a.write(std::string("first"));
  b.write(std::string("second"));
  a.commit();
  EXPECT_EQ(read(at("same.txt")), "first");
  b.commit();  // onto an existing file: through a temporary beside it, renamed
  EXPECT_EQ(fs::path(b.temp_path()).parent_path(), dir_);
  EXPECT_EQ(read(at("same.txt")), "second");
  EXPECT_EQ(entries(), 1);
}

TEST_F(OutputFileTest, TemporaryNameStaysWithinNameMax) {
  const std::string long_name(255, 'n');
  const std::string temp = temp_name_for(at(long_name), "abcdefghijkl");
  EXPECT_LE(fs::path(temp).filename().string().size(), 255u);
  EXPECT_EQ(fs::path(temp).parent_path(), dir_);
  EXPECT_EQ(temp_name_for("plain.exr", "r"), ".plain.exr.tmp.r");
}

TEST_F(OutputFileTest, MissingFolderIsAUserError) {
  EXPECT_THROW(OutputFile(at("no/such/folder/f.exr")), UserError);
}

TEST_F(OutputFileTest, InputsMustBeRegularFiles) {
  write_text_file(at("in.txt"), "text");
  EXPECT_EQ(read_regular_file(at("in.txt"), "--x"), "text");
  ASSERT_EQ(::mkfifo(at("fifo").c_str(), 0600), 0);
  try {
    (void)read_regular_file(at("fifo"), "--tf");  // must not block in open()
    FAIL() << "a FIFO was read";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("--tf " + at("fifo") + ": it is a FIFO"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)read_regular_file(dir_.string(), "--tf"), UserError);
  EXPECT_THROW((void)read_regular_file("/dev/null", "--tf"), UserError);
  EXPECT_THROW((void)read_regular_file(at("missing"), "--tf"), UserError);
}

// An output that exists is refused unless --overwrite is given, naming the file and both ways out.
TEST_F(OutputFileTest, ExistingOutputNeedsOverwrite) {
  Options o;
  o.output = at("frame.exr");
  o.png = at("frame.png");
  check_output_paths(o, 1);  // nothing there yet
  std::ofstream(at("frame.png")) << "old";
  try {
    check_output_paths(o, 1);
    FAIL() << "an existing --png was accepted without --overwrite";
  } catch (const UserError& e) {
    EXPECT_EQ(std::string(e.what()),
              at("frame.png") + " exists: give --overwrite to replace it, or another --png");
  }
  o.overwrite = true;
  EXPECT_NO_THROW(check_output_paths(o, 1));
  EXPECT_EQ(read(at("frame.png")), "old");  // checking touches nothing
}

TEST_F(OutputFileTest, ExistingLocalImageNeedsOverwrite) {
  Options o;
  o.no_output = true;
  o.dump_local_dir = at("local");
  fs::create_directory(at("local"));
  std::ofstream(at("local/frame.0000.rank.0001.exr")) << "old";
  EXPECT_NO_THROW(check_output_paths(o, 1));  // rank 1 is not in a 1-rank run
  EXPECT_THROW(check_output_paths(o, 2), UserError);
  o.overwrite = true;
  EXPECT_NO_THROW(check_output_paths(o, 2));
}

TEST_F(OutputFileTest, OutputsWrittenNamesEveryKind) {
  Options o;
  o.output = "out/frame.exr";
  EXPECT_EQ(outputs_written(o), "wrote out/frame.exr");
  o.frames = 3;
  o.output = "out/f%02d.exr";
  o.png = "out/p.png";
  o.report_path = "out/run.json";
  o.dump_local_dir = "out/local";
  EXPECT_EQ(outputs_written(o),
            "wrote out/f00.exr to out/f02.exr (3 frames), out/p.0000.png to out/p.0002.png "
            "(3 frames), out/run.json, the local images in out/local");
  o.no_output = true;
  o.report_path.clear();
  o.dump_local_dir.clear();
  EXPECT_EQ(outputs_written(o), "");
}

}  // namespace
}  // namespace deltacast
