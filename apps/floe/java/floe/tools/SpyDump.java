package floe.tools;

import java.awt.Component;
import java.awt.Container;
import java.awt.Frame;
import java.util.Arrays;
import javax.swing.JTable;
import javax.swing.SwingUtilities;
import javax.swing.table.TableModel;

/**
 * Runs lcm.spy.Spy, waits, then prints the channel table it shows (one line
 * per channel, tab-separated columns) and exits. Used by `floe spy --dump`
 * to check from a script or test that lcm-spy sees and decodes floe types.
 * Needs a display (Xvfb works).
 */
public class SpyDump {
  public static void main(String[] args) throws Exception {
    final double seconds = Double.parseDouble(args[0]);
    lcm.spy.Spy.main(Arrays.copyOfRange(args, 1, args.length));
    Thread.sleep((long) (seconds * 1000));
    SwingUtilities.invokeAndWait(() -> {
      for (Frame f : Frame.getFrames()) dump(f);
    });
    System.out.flush();
    System.exit(0);
  }

  private static void dump(Component c) {
    if (c instanceof JTable) {
      TableModel m = ((JTable) c).getModel();
      StringBuilder header = new StringBuilder("#");
      for (int col = 0; col < m.getColumnCount(); ++col) header.append('\t').append(m.getColumnName(col));
      System.out.println(header);
      for (int row = 0; row < m.getRowCount(); ++row) {
        StringBuilder line = new StringBuilder();
        for (int col = 0; col < m.getColumnCount(); ++col) {
          if (col > 0) line.append('\t');
          line.append(String.valueOf(m.getValueAt(row, col)));
        }
        System.out.println(line);
      }
    }
    if (c instanceof Container)
      for (Component child : ((Container) c).getComponents()) dump(child);
  }
}
