// What a file manager and a user at a shell do: `ringalign --screenshot OUT.png
// SESSION` renders the window with that session's spectra, through the real
// binary; a file that does not exist is refused before any window opens.
#include <QImage>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>

namespace {

const QColor kDropColor(31, 119, 180);  // ui/plots.cpp: the drop spectrum's pen
const QColor kThruColor(214, 96, 26);

struct Outcome {
    int exitCode = -1;
    QString err;
};

Outcome run(const QStringList& args) {
    QProcess process;
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert("QT_QPA_PLATFORM", "offscreen");
    env.insert("XDG_CONFIG_HOME", QDir::tempPath() + "/ringalign-cli-gui-config");
    env.insert("XDG_DATA_HOME", QDir::tempPath() + "/ringalign-cli-gui-data");
    process.setProcessEnvironment(env);
    process.start(RINGALIGN_BINARY, args);
    if (!process.waitForFinished(180000)) return {};
    return {process.exitCode(), QString::fromUtf8(process.readAllStandardError())};
}

int pixelsOf(const QImage& image, const QColor& color) {
    int n = 0;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) n += QColor(image.pixel(x, y)) == color;
    return n;
}

}  // namespace

class CommandLineTest : public QObject {
    Q_OBJECT
private slots:
    void screenshotOfASessionShowsItsSpectra() {
        QTemporaryDir dir;
        const QString session = dir.filePath("die-a.json");
        const Outcome aligned = run({"align", "--target", "1550.6", "--sim", "--chip", "A", "--session", session});
        QVERIFY2(aligned.exitCode == 0 || aligned.exitCode == 1, qPrintable(aligned.err));

        const QString empty = dir.filePath("empty.png"), shown = dir.filePath("shown.png");
        QCOMPARE(run({"--screenshot", empty}).exitCode, 0);
        const Outcome withSession = run({"--screenshot", shown, session});
        QVERIFY2(withSession.exitCode == 0, qPrintable(withSession.err));
        const QImage emptyImage(empty), shownImage(shown);
        QVERIFY(!shownImage.isNull());
        // The spectrum plot draws the drop and through curves in their own colours.
        const int dropBefore = pixelsOf(emptyImage, kDropColor), dropAfter = pixelsOf(shownImage, kDropColor);
        const int thruAfter = pixelsOf(shownImage, kThruColor);
        QVERIFY2(dropAfter > dropBefore + 200, qPrintable(QString("drop pixels %1 -> %2").arg(dropBefore).arg(dropAfter)));
        QVERIFY2(thruAfter > 200, qPrintable(QString("through pixels %1").arg(thruAfter)));
    }

    void aMissingFileIsRefusedWithExitTwo() {
        QTemporaryDir dir;
        const Outcome r = run({"--screenshot", dir.filePath("x.png"), dir.filePath("no-such-session.json")});
        QCOMPARE(r.exitCode, 2);
        QVERIFY2(r.err.contains("no-such-session.json"), qPrintable(r.err));
        QVERIFY(!QFile::exists(dir.filePath("x.png")));
    }

    void aLogFileThatCannotBeOpenedIsExitThree() {
        QTemporaryDir dir;
        QFile blocker(dir.filePath("not-a-folder"));
        QVERIFY(blocker.open(QIODevice::WriteOnly));
        blocker.close();
        const Outcome r = run({"--log-file", dir.filePath("not-a-folder/ringalign.log"), "--screenshot", dir.filePath("x.png")});
        QCOMPARE(r.exitCode, 3);
        QVERIFY2(r.err.contains("--log-file") && r.err.contains("not-a-folder/ringalign.log"), qPrintable(r.err));
        // a log file that can be opened gets the window's lines
        const QString log = dir.filePath("logs/run.log");
        QCOMPARE(run({"--log-file", log, "--screenshot", dir.filePath("y.png")}).exitCode, 0);
        QFile file(log);
        QVERIFY(file.open(QIODevice::ReadOnly));
        QVERIFY(file.readAll().contains("RingAlign ready"));
    }
};

QTEST_GUILESS_MAIN(CommandLineTest)
#include "test_command_line.moc"
